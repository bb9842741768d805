// Registry, shared functions and option validation for the Jacobian variants.
#include "softbench/servo/jacobian.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "softbench/common/check.h"

namespace sb::servo {

const char* ToString(JacobianStatus s) {
  switch (s) {
    case JacobianStatus::kOk: return "ok";
    case JacobianStatus::kSingular: return "singular";
    case JacobianStatus::kNonFinite: return "non_finite";
    case JacobianStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

std::string JacobianResult::Report() const {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s, %.3f ms, %lldx%lld, sigma %.2e..%.2e", ToString(status), cost_ms,
                static_cast<long long>(J_sp.rows()), static_cast<long long>(J_sp.cols()), sigma_min, sigma_max);
  return buf;
}

const char* ToString(ExactSolver s) { return s == ExactSolver::kDirect ? "direct" : "refine"; }

ExactSolver ExactSolverFromString(const std::string& s, const std::string& field) {
  if (s == "direct") return ExactSolver::kDirect;
  if (s == "refine") return ExactSolver::kRefine;
  InvalidArgument(field, s, "must be one of direct, refine");
}

void ExactJacobianOptions::Validate(const std::string& prefix) const {
  if (solver != ExactSolver::kDirect && solver != ExactSolver::kRefine)
    InvalidArgument(prefix + ".solver", static_cast<int>(solver), "must be direct or refine");
  ValidateExactFactorization(factorization, prefix + ".factorization");
  if (!(tolerance > 0.0 && tolerance <= 1e-3))
    InvalidArgument(prefix + ".tolerance", tolerance, "must be in (0, 1e-3]");
  if (max_refinements < 1) InvalidArgument(prefix + ".max_refinements", max_refinements, "must be >= 1");
}

void NumericJacobianOptions::Validate(const std::string& prefix) const {
  if (!(step > 0.0) || !std::isfinite(step)) InvalidArgument(prefix + ".step", step, "must be finite and > 0");
  solve.Validate(prefix + ".solve");
  residual.Validate(prefix + ".residual");
}

void DiminishingRigidityOptions::Validate(const std::string& prefix) const {
  if (!(k_translation >= 0.0) || !std::isfinite(k_translation))
    InvalidArgument(prefix + ".k_translation", k_translation, "must be finite and >= 0");
  if (!(k_rotation >= 0.0) || !std::isfinite(k_rotation))
    InvalidArgument(prefix + ".k_rotation", k_rotation, "must be finite and >= 0");
}

void FinishJacobian(JacobianResult* r, std::chrono::steady_clock::time_point t0) {
  FinishJacobian(r);
  r->cost_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void FinishJacobian(JacobianResult* r) {
  if (!r->J_sp.allFinite() || (r->J_sg.size() > 0 && !r->J_sg.allFinite())) {
    r->status = JacobianStatus::kNonFinite;
    r->sigma_min = r->sigma_max = 0.0;
    // Never hand NaN downstream: a non-finite Jacobian becomes zero (the status says why).
    r->J_sp.setZero();
    r->J_sg.setZero();
    return;
  }
  if (r->J_sp.size() == 0) return;
  // Singular values of a tall J_sp from its small R factor (same values, much cheaper).
  Eigen::MatrixXd small;
  if (r->J_sp.rows() > r->J_sp.cols()) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(r->J_sp);
    small = qr.matrixQR().topRows(r->J_sp.cols()).triangularView<Eigen::Upper>();
  } else {
    small = r->J_sp;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(small);
  const auto& sv = svd.singularValues();
  r->sigma_max = sv.size() ? sv(0) : 0.0;
  // A wide J_sp (fewer servoed coordinates than gripper DOFs) has rank <= rows: report the
  // smallest of the min(rows, cols) singular values.
  r->sigma_min = sv.size() ? sv(sv.size() - 1) : 0.0;
  if (r->status == JacobianStatus::kOk && (r->sigma_max == 0.0 || r->sigma_min <= 1e-10 * r->sigma_max))
    r->status = JacobianStatus::kSingular;
}

std::vector<Vec3> GripperOrigins(const JacobianInput& in, const NodePartition& p) {
  if (static_cast<int>(in.X_WG.size()) != p.NumGrippers())
    InvalidArgument("servo.jacobian.X_WG.size", in.X_WG.size(),
                    "must equal the gripper count " + std::to_string(p.NumGrippers()));
  std::vector<Vec3> o;
  for (const auto& X : in.X_WG) o.push_back(X.translation());
  return o;
}

const Points& CheckInput(const JacobianInput& in, const lattice::LatticeModel& model, const NodePartition& p,
                         lattice::Rotations* R) {
  if (in.s == nullptr) InvalidArgument("servo.jacobian.s", "null", "must point to the current lattice");
  if (in.s->cols() != model.NumNodes())
    InvalidArgument("servo.jacobian.s.cols", in.s->cols(), "must equal the node count " + std::to_string(model.NumNodes()));
  if (static_cast<int>(in.X_WG.size()) != p.NumGrippers())
    InvalidArgument("servo.jacobian.X_WG.size", in.X_WG.size(),
                    "must equal the gripper count " + std::to_string(p.NumGrippers()));
  if (R != nullptr) {
    if (in.R != nullptr) {
      if (static_cast<int>(in.R->size()) != model.NumNodes())
        InvalidArgument("servo.jacobian.R.size", in.R->size(), "must equal the node count");
      *R = *in.R;
    } else if (in.s->allFinite()) {
      lattice::ComputeRotations(model, *in.s, R);
    }
  }
  return *in.s;
}

namespace {

class FunctionJacobian final : public JacobianProvider {
 public:
  FunctionJacobian(std::string name, JacobianFunction fn) : name_(std::move(name)), fn_(std::move(fn)) {}
  std::string Name() const override { return name_; }
  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult r = fn_(in);
    FinishJacobian(&r, t0);
    return r;
  }

 private:
  std::string name_;
  JacobianFunction fn_;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakeFunctionJacobian(std::string name, JacobianFunction fn) {
  if (!fn) InvalidArgument("servo.jacobian." + name, "empty function", "must be callable");
  return std::make_unique<FunctionJacobian>(std::move(name), std::move(fn));
}

JacobianResult GripperFiniteDifferences(const std::vector<Isometry3>& X_WG, int num_servoed, double step,
                                        double rot_step, const MeasureServoed& measure) {
  if (!(step > 0.0)) InvalidArgument("servo.jacobian.fd.step", step, "must be > 0");
  if (!(rot_step > 0.0)) InvalidArgument("servo.jacobian.fd.rot_step", rot_step, "must be > 0");
  const int m = static_cast<int>(X_WG.size());
  JacobianResult r;
  r.J_sp = Eigen::MatrixXd::Zero(3 * num_servoed, 6 * m);
  for (int l = 0; l < m; ++l) {
    for (int d = 0; d < 6; ++d) {
      const double h = d < 3 ? step : rot_step;
      Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
      e(d) = 1.0;
      std::vector<Isometry3> Xp = X_WG, Xm = X_WG;
      Xp[l] = IntegrateTwist(X_WG[l], Twist::FromVector(e), h);
      Xm[l] = IntegrateTwist(X_WG[l], Twist::FromVector(e), -h);
      const Points sp = measure(Xp), sm = measure(Xm);
      if (sp.cols() != num_servoed || sm.cols() != num_servoed)
        InvalidArgument("servo.jacobian.fd.measure.cols", sp.cols(), "must equal num_servoed " + std::to_string(num_servoed));
      const Points diff = (sp - sm) / (2 * h);
      r.J_sp.col(6 * l + d) = Eigen::Map<const Eigen::VectorXd>(diff.data(), diff.size());
    }
  }
  if (!r.J_sp.allFinite()) {
    r.status = JacobianStatus::kNonFinite;
    r.J_sp.setZero();
  }
  return r;
}

namespace variants {

// The shipped variants' factories with one signature (the registry's factory column);
// variants written after the registry define theirs in their own file.
std::unique_ptr<JacobianProvider> Paper(const lattice::LatticeModel& m, const NodePartition& p, const JacobianOptions&) {
  return MakePaperJacobian(m, p);
}
std::unique_ptr<JacobianProvider> Exact(const lattice::LatticeModel& m, const NodePartition& p, const JacobianOptions& o) {
  return MakeExactJacobian(m, p, o.exact);
}
std::unique_ptr<JacobianProvider> Numeric(const lattice::LatticeModel& m, const NodePartition& p, const JacobianOptions& o) {
  return MakeNumericJacobian(m, p, o.numeric);
}
std::unique_ptr<JacobianProvider> Laplacian(const lattice::LatticeModel& m, const NodePartition& p, const JacobianOptions&) {
  return MakeLaplacianJacobian(m, p);
}
std::unique_ptr<JacobianProvider> DiminishingRigidity(const lattice::LatticeModel& m, const NodePartition& p,
                                                      const JacobianOptions& o) {
  return MakeDiminishingRigidityJacobian(m, p, o.diminishing_rigidity);
}
std::unique_ptr<JacobianProvider> RunnerProvided(const lattice::LatticeModel&, const NodePartition&, const JacobianOptions&) {
  return nullptr;  // MakeJacobian reports it (the name is known there)
}

}  // namespace variants

namespace {

// Factories added at run time (RegisterJacobian: the bench's "sim", tests); they take
// precedence over the registered list's.
std::map<std::string, JacobianFactory>& Added() {
  static std::map<std::string, JacobianFactory> reg;
  return reg;
}

#define SB_JACOBIAN_FACTORY_ENTRY(name, factory, traits, description) {name, &variants::factory},
const std::map<std::string, JacobianFactory>& Registered() {
  static const std::map<std::string, JacobianFactory> reg = {SB_JACOBIAN_VARIANTS(SB_JACOBIAN_FACTORY_ENTRY)};
  return reg;
}
#undef SB_JACOBIAN_FACTORY_ENTRY

}  // namespace

void RegisterJacobian(const std::string& name, JacobianFactory factory) { Added()[name] = std::move(factory); }

std::vector<std::string> JacobianNames() {
  std::vector<std::string> names = JacobianVariantNames();
  for (const auto& [n, f] : Added())
    if (FindJacobianVariant(n) == nullptr) names.push_back(n);
  return names;
}

std::unique_ptr<JacobianProvider> MakeJacobian(const std::string& name, const lattice::LatticeModel& model,
                                               const NodePartition& p, const JacobianOptions& o) {
  if (const auto it = Added().find(name); it != Added().end()) return it->second(model, p, o);
  const auto it = Registered().find(name);
  if (it == Registered().end()) {
    std::string all;
    for (const auto& n : JacobianNames()) all += (all.empty() ? "" : ", ") + n;
    InvalidArgument("servo.jacobian", name, "must be one of " + all);
  }
  if (JacobianHas(name, kRunnerProvided))
    InvalidArgument("servo.jacobian", name, "is provided by the episode runner (needs the simulator), not by MakeJacobian");
  return it->second(model, p, o);
}

}  // namespace sb::servo
