#include "sim_jacobian.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "softbench/bench/scenario.h"
#include "softbench/common/check.h"

namespace sb::bench {

SimJacobianOptions SimJacobianOptionsFor(const ServoSpec& servo) {
  SimJacobianOptions o;
  o.stiffness_scale = servo.sim_stiffness_scale;
  o.settle.window_tol = servo.sim_settle_tolerance;
  o.settle.max_time = servo.sim_settle_max_time;
  return o;
}

void SimJacobianOptions::Validate(const std::string& p) const {
  if (!(step > 0) || !std::isfinite(step)) InvalidArgument(p + ".step", step, "must be finite and > 0");
  if (!(rot_step > 0) || !std::isfinite(rot_step)) InvalidArgument(p + ".rot_step", rot_step, "must be finite and > 0");
  if (!(stiffness_scale > 0) || !std::isfinite(stiffness_scale))
    InvalidArgument("servo.sim_stiffness_scale", stiffness_scale, "must be finite and > 0");
  if (!(command_time > 0)) InvalidArgument(p + ".command_time", command_time, "must be > 0");
  if (!(regularisation > 0)) InvalidArgument(p + ".regularisation", regularisation, "must be > 0");
  settle.Validate(p + ".settle");
}

sim::Material ScaledMaterial(const sim::Material& m, sim::ObjectKind kind, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) InvalidArgument("servo.sim_stiffness_scale", scale, "must be finite and > 0");
  sim::Material out = m;
  if (sim::IsTetKind(kind)) {
    out.youngs_modulus *= scale;
  } else {
    out.stretch_stiffness *= scale;
    out.bend_stiffness *= scale;
  }
  return out;
}

NodeFit::NodeFit(const lattice::LatticeModel& model, const Points& p_u, double regularisation)
    : model_(&model), p_u_(p_u) {
  const Eigen::SparseMatrix<double>& B = model.BindingMatrix();  // n × nl
  Bt_ = B.transpose();
  Eigen::SparseMatrix<double> A = Bt_ * B;
  const Eigen::SparseMatrix<double>& L = model.Laplacian();
  const double trA = A.diagonal().sum(), trL = L.diagonal().sum();
  const double lambda = regularisation * (trL > 0 ? trA / trL : 1.0);
  A += lambda * L;
  solver_.compute(A);
  if (solver_.info() != Eigen::Success)
    InvalidArgument("lattice", "binding matrix", "BᵀB + λL is not positive definite (a lattice component binds no point)");
}

Points NodeFit::Nodes(const Points& p) const {
  const Eigen::MatrixXd rhs = Bt_ * (p - p_u_).transpose();  // nl × 3
  const Eigen::MatrixXd ds = solver_.solve(rhs);
  return model_->RestNodes() + ds.transpose();
}

SimJacobian::SimJacobian(const lattice::LatticeModel& model, std::vector<int> servoed,
                         const std::vector<sim::SurfaceSample>& samples, const Points& p_u, SimJacobianOptions options)
    : servoed_(std::move(servoed)), samples_(&samples), fit_(model, p_u, options.regularisation), opt_(options) {
  opt_.Validate();
}

namespace {
servo::JacobianStatus Worse(servo::JacobianStatus a, servo::JacobianStatus b) {
  auto rank = [](servo::JacobianStatus s) {
    return s == servo::JacobianStatus::kNonFinite ? 2 : s == servo::JacobianStatus::kNotConverged ? 1 : 0;
  };
  return rank(b) > rank(a) ? b : a;
}
servo::JacobianStatus FromSim(const sim::StepResult& r) {
  if (r.status == sim::SimStatus::kDiverged) return servo::JacobianStatus::kNonFinite;
  if (r.status == sim::SimStatus::kNotSettled) return servo::JacobianStatus::kNotConverged;
  return servo::JacobianStatus::kOk;
}
}  // namespace

std::unique_ptr<sim::SimWorld> SimJacobian::SettledBase(const sim::SimWorld& truth, double scale, Response* r) const {
  auto base = truth.CloneWithMaterial(ScaledMaterial(truth.spec().material, truth.spec().kind, scale));
  const sim::StepResult sr = base->Settle(opt_.settle);
  r->sim_steps += sr.steps;
  r->status = Worse(r->status, FromSim(sr));
  return base;
}

Eigen::VectorXd SimJacobian::Measure(const sim::SimWorld& base, const Eigen::VectorXd& xi, double h, Response* r) const {
  const int m = base.NumGrippers();
  const double dt = base.options().dt;
  const double T = std::max(1L, std::lround(opt_.command_time / dt)) * dt;
  Points nodes[2];
  for (int sgn = 0; sgn < 2; ++sgn) {
    auto c = base.Clone();
    std::vector<Twist> tw(m);
    const double f = (sgn == 0 ? h : -h) / T;
    for (int g = 0; g < m; ++g) {
      tw[g].v = f * xi.segment<3>(6 * g);
      tw[g].w = f * xi.segment<3>(6 * g + 3);
    }
    const sim::StepResult sr = c->Command(tw, T, opt_.settle);
    r->sim_steps += sr.steps;
    r->status = Worse(r->status, FromSim(sr));
    const Points p = c->Evaluate(*samples_);
    if (!p.allFinite()) {
      r->status = servo::JacobianStatus::kNonFinite;
      return Eigen::VectorXd::Zero(3 * servoed_.size());
    }
    nodes[sgn] = fit_.Nodes(p);
  }
  Eigen::VectorXd d(3 * servoed_.size());
  for (size_t a = 0; a < servoed_.size(); ++a)
    d.segment<3>(3 * a) = (nodes[0].col(servoed_[a]) - nodes[1].col(servoed_[a])) / (2 * h);
  return d;
}

servo::JacobianResult SimJacobian::Compute(const sim::SimWorld& truth) {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = truth.NumGrippers();
  servo::JacobianResult res;
  res.J_sp = Eigen::MatrixXd::Zero(3 * servoed_.size(), 6 * m);
  Response r;
  auto base = SettledBase(truth, opt_.stiffness_scale, &r);
  for (int k = 0; k < 6 * m && r.status != servo::JacobianStatus::kNonFinite; ++k) {
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(6 * m);
    xi[k] = 1.0;
    res.J_sp.col(k) = Measure(*base, xi, k % 6 < 3 ? opt_.step : opt_.rot_step, &r);
  }
  last_steps_ = r.sim_steps;
  res.status = r.status;
  if (res.status == servo::JacobianStatus::kNonFinite || !res.J_sp.allFinite()) {
    res.status = servo::JacobianStatus::kNonFinite;
    res.J_sp.setZero();
  }
  servo::FinishJacobian(&res, t0);
  return res;
}

Response SimJacobian::TrueMotion(const sim::SimWorld& truth, const Eigen::VectorXd& xi, double scale) const {
  return TrueMotions(truth, {xi}, scale).front();
}

std::vector<Response> SimJacobian::TrueMotions(const sim::SimWorld& truth, const std::vector<Eigen::VectorXd>& xis,
                                               double scale) const {
  const int m = truth.NumGrippers();
  Response base_r;
  std::unique_ptr<sim::SimWorld> base;
  std::vector<Response> out;
  for (const Eigen::VectorXd& xi : xis) {
    if (xi.size() != 6 * m) InvalidArgument("xi.size", xi.size(), "must be 6 x grippers = " + std::to_string(6 * m));
    double h = std::numeric_limits<double>::infinity();  // largest gripper move = step / rot_step
    for (int g = 0; g < m; ++g) {
      const double v = xi.segment<3>(6 * g).norm(), w = xi.segment<3>(6 * g + 3).norm();
      if (v > 0) h = std::min(h, opt_.step / v);
      if (w > 0) h = std::min(h, opt_.rot_step / w);
    }
    Response r;
    if (!std::isfinite(h)) {  // zero twist: no motion
      r.d = Eigen::VectorXd::Zero(3 * servoed_.size());
      out.push_back(r);
      continue;
    }
    if (!base) base = SettledBase(truth, scale, &base_r);
    r.status = base_r.status;
    r.d = Measure(*base, xi, h, &r);
    out.push_back(r);
  }
  if (!out.empty()) out.front().sim_steps += base_r.sim_steps;
  return out;
}

servo::JacobianOptions ControlLoopJacobianOptions() {
  servo::JacobianOptions o;
  o.exact.compute_jsg = false;
  // "numeric" in the control loop (ARAP-SS style): perturb the 6 m gripper DOFs, not every
  // gripped node, with a solver tolerance that suits a 30 Hz loop rather than a reference.
  o.numeric.per_node = false;
  o.numeric.step = 1e-3;
  o.numeric.solve = {60, 1e-7};
  return o;
}

}  // namespace sb::bench
