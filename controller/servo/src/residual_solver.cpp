// Chord-Newton solve of g_r(s) = target_r (residual_solver.h).
#include "softbench/servo/residual_solver.h"

#include <cmath>

#include "softbench/common/check.h"
#include "softbench/servo/arap_hessian.h"

namespace sb::servo {

void ResidualSolveOptions::Validate(const std::string& prefix) const {
  if (max_iterations < 1) InvalidArgument(prefix + ".max_iterations", max_iterations, "must be >= 1");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) InvalidArgument(prefix + ".tolerance", tolerance, "must be finite and > 0");
}

struct ResidualSolver::Impl {
  explicit Impl(const lattice::LatticeModel& m) : hess(m) {}
  ArapHessian hess;
  Eigen::SparseMatrix<double> S;  // selects the r rows (3 per node)
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  bool factored = false;
};

ResidualSolver::ResidualSolver(const lattice::LatticeModel& model, std::vector<int> nodes_r)
    : model_(&model), r_(std::move(nodes_r)), impl_(std::make_unique<Impl>(model)) {
  std::vector<Eigen::Triplet<double>> t;
  for (size_t a = 0; a < r_.size(); ++a)
    for (int c = 0; c < 3; ++c) t.emplace_back(3 * static_cast<int>(a) + c, 3 * r_[a] + c, 1.0);
  impl_->S.resize(3 * static_cast<int>(r_.size()), 3 * model.NumNodes());
  impl_->S.setFromTriplets(t.begin(), t.end());
}

ResidualSolver::~ResidualSolver() = default;

Points ResidualSolver::Gradient(const Points& s) const {
  lattice::Rotations R;
  lattice::ComputeRotations(*model_, s, &R);
  return ArapGradient(*model_, s, R);
}

bool ResidualSolver::Factor(const Points& s) {
  impl_->factored = false;
  if (!s.allFinite()) return false;
  lattice::Rotations R;
  lattice::ComputeRotations(*model_, s, &R);
  if (!impl_->hess.Assemble(s, R)) return false;
  const Eigen::SparseMatrix<double> Hrr = impl_->S * impl_->hess.H() * impl_->S.transpose();
  impl_->lu.compute(Hrr);
  impl_->factored = impl_->lu.info() == Eigen::Success;
  return impl_->factored;
}

ResidualSolveResult ResidualSolver::Solve(const Points& target, Points* s, const ResidualSolveOptions& o) {
  o.Validate();
  ResidualSolveResult res;
  if (!impl_->factored) return res;
  const int nr = static_cast<int>(r_.size());
  Eigen::VectorXd d(3 * nr);
  for (int it = 0; it <= o.max_iterations; ++it) {
    const Points g = Gradient(*s);
    double worst = 0.0;
    for (int a = 0; a < nr; ++a) {
      d.segment<3>(3 * a) = g.col(r_[a]) - target.col(r_[a]);
      worst = std::max(worst, d.segment<3>(3 * a).cwiseAbs().maxCoeff());
    }
    res.residual = std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
    res.iterations = it;
    if (!std::isfinite(worst)) return res;
    if (worst < o.tolerance) {
      res.converged = true;
      return res;
    }
    if (it == o.max_iterations) break;
    // A chord step far from the factored point contracts slowly: refactor every 10 steps.
    if (it > 0 && it % 10 == 0 && !Factor(*s)) return res;
    const Eigen::VectorXd step = impl_->lu.solve(d);
    for (int a = 0; a < nr; ++a) s->col(r_[a]) -= step.segment<3>(3 * a);
  }
  return res;
}

}  // namespace sb::servo
