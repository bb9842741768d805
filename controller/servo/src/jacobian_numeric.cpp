// "numeric" Jacobian (ARAP-SS, Shetab-Bushehri et al. 2022): central differences through the
// full nonlinear ARAP solve with the gripped nodes as fixed handles.
// Step choice: the central-difference truncation error is ~ h²·|∂³s/∂s_g³| ~ (h/ℓ)² with ℓ the
// edge length (ARAP is scale free), and the solver error enters as tol/h. With h = 1e-5 m and
// tol = 1e-13 m both stay below ~1e-7 relative for ℓ >= 1 cm.
// Note: the solves start from the given s; if s is not an ARAP equilibrium for its gripped
// positions, the result is the Jacobian at the equilibrium those gripped positions imply.
#include <chrono>
#include <cmath>

#include "softbench/common/check.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"

namespace sb::servo {

namespace {

class NumericJacobian final : public JacobianProvider {
 public:
  NumericJacobian(const lattice::LatticeModel& model, const NodePartition& p, NumericJacobianOptions o)
      : model_(&model), p_(p), opt_(o), gripped_(p.AllGripped()), solver_(model, gripped_),
        residual_(model, NonGripped(p)) {}

  std::string Name() const override { return "numeric"; }

  static std::vector<int> NonGripped(const NodePartition& p) {
    std::vector<int> r(p.servoed.begin(), p.servoed.end());
    r.insert(r.end(), p.free.begin(), p.free.end());
    return r;
  }

  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, nullptr);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    const int ns = static_cast<int>(p_.servoed.size());
    const int ng = static_cast<int>(gripped_.size());
    const int m = p_.NumGrippers();
    res.J_sp = Eigen::MatrixXd::Zero(3 * ns, 6 * m);
    if (!s.allFinite()) {
      res.status = JacobianStatus::kNonFinite;
      res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * ng);
      FinishJacobian(&res);
      return res;
    }
    Points sg(3, ng);
    for (int k = 0; k < ng; ++k) sg.col(k) = s.col(gripped_[k]);
    bool converged = true, finite = true;
    const bool fixed_residual = opt_.method == NumericMethod::kFixedResidual;
    Points target;  // kFixedResidual: g(s), kept on the non-gripped nodes by every solve
    if (fixed_residual) {
      target = residual_.Gradient(s);
      if (!residual_.Factor(s)) {
        res.status = JacobianStatus::kSingular;
        res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * ng);
        FinishJacobian(&res, t0);
        return res;
      }
    }
    // One solve with the gripped nodes at g; false if it did not converge.
    auto solve = [&](const Points& g, Points* out) {
      if (fixed_residual) {
        for (int k = 0; k < ng; ++k) out->col(gripped_[k]) = g.col(k);
        const ResidualSolveResult r = residual_.Solve(target, out, opt_.residual);
        if (!std::isfinite(r.residual)) finite = false;
        return r.converged;
      }
      const auto r = solver_.Solve(g, out, nullptr, opt_.solve);
      if (r.status == lattice::ArapStatus::kNonFinite || r.status == lattice::ArapStatus::kFactorizationFailed)
        finite = false;
      return r.status != lattice::ArapStatus::kMaxIterations;
    };
    // Servoed displacement between the solves with gripped positions g_plus and g_minus.
    auto diff = [&](const Points& g_plus, const Points& g_minus, double h) {
      Eigen::VectorXd col(3 * ns);
      Points sp = s, sm = s;
      if (!solve(g_plus, &sp)) converged = false;
      if (!solve(g_minus, &sm)) converged = false;
      for (int a = 0; a < ns; ++a) col.segment<3>(3 * a) = (sp.col(p_.servoed[a]) - sm.col(p_.servoed[a])) / (2 * h);
      return col;
    };
    const double h = opt_.step;
    if (opt_.per_node) {
      res.J_sg.resize(3 * ns, 3 * ng);
      for (int k = 0; k < ng; ++k) {
        for (int c = 0; c < 3; ++c) {
          Points gp = sg, gm = sg;
          gp(c, k) += h;
          gm(c, k) -= h;
          res.J_sg.col(3 * k + c) = diff(gp, gm, h);
        }
      }
      res.J_sp = res.J_sg * GraspMatrix(p_, s, origins);
    } else {
      int k0 = 0;
      for (int l = 0; l < m; ++l) {
        const int nk = static_cast<int>(p_.gripped[l].size());
        double reach = 0.0;
        for (int k = 0; k < nk; ++k) reach = std::max(reach, (sg.col(k0 + k) - origins[l]).norm());
        for (int d = 0; d < 6; ++d) {
          const double hd = d < 3 ? h : h / std::max(reach, 1e-3);
          Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
          e(d) = 1.0;
          const Twist V = Twist::FromVector(e);
          Isometry3 X = Isometry3::Identity();
          X.translation() = origins[l];
          // Gripped nodes move rigidly with the gripper: p' = X(±hd) X⁻¹ p (exact on SE(3)).
          const Isometry3 Tp = IntegrateTwist(X, V, hd) * X.inverse();
          const Isometry3 Tm = IntegrateTwist(X, V, -hd) * X.inverse();
          Points gp = sg, gm = sg;
          for (int k = 0; k < nk; ++k) {
            gp.col(k0 + k) = Tp * Vec3(sg.col(k0 + k));
            gm.col(k0 + k) = Tm * Vec3(sg.col(k0 + k));
          }
          res.J_sp.col(6 * l + d) = diff(gp, gm, hd);
        }
        k0 += nk;
      }
    }
    if (!finite) res.status = JacobianStatus::kNonFinite;
    else if (!converged) res.status = JacobianStatus::kNotConverged;
    FinishJacobian(&res, t0);
    return res;
  }

 private:
  const lattice::LatticeModel* model_;
  NodePartition p_;
  NumericJacobianOptions opt_;
  std::vector<int> gripped_;
  lattice::ArapSolver solver_;
  ResidualSolver residual_;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakeNumericJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                      const NumericJacobianOptions& o) {
  o.Validate();
  return std::make_unique<NumericJacobian>(model, p, o);
}

}  // namespace sb::servo
