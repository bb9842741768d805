// ARAP core: optimal rotations, right-hand side, energy and the flip-flop solver with
// fixed ("handle") nodes. Shared by tracking, the Jacobians, the ARAP plant and the planner.
#include "softbench/lattice/arap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "softbench/common/check.h"
#include "softbench/lattice/rotation_fit.h"

namespace sb::lattice {

void ComputeRotations(const LatticeModel& model, const Points& s, Rotations* R) {
  SB_CHECK(R != nullptr);
  const int nl = model.NumNodes();
  SB_CHECK(s.cols() == nl);
  R->resize(nl);
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  for (int i = 0; i < nl; ++i) {
    Mat3 F = Mat3::Zero();
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      F.noalias() += w[e] * (s.col(i) - s.col(j)) * (su.col(i) - su.col(j)).transpose();
    }
    (*R)[i] = PolarRotation(F);
  }
}

void ArapRhs(const LatticeModel& model, const Rotations& R, Points* b) {
  SB_CHECK(b != nullptr);
  const int nl = model.NumNodes();
  SB_CHECK(static_cast<int>(R.size()) == nl);
  b->resize(3, nl);
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  for (int i = 0; i < nl; ++i) {
    Vec3 bi = Vec3::Zero();
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      bi.noalias() += (0.5 * w[e]) * (R[i] + R[j]) * (su.col(i) - su.col(j));
    }
    b->col(i) = bi;
  }
}

double ArapEnergy(const LatticeModel& model, const Points& s, const Rotations& R) {
  const int nl = model.NumNodes();
  SB_CHECK(s.cols() == nl && static_cast<int>(R.size()) == nl);
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  double E = 0.0;
  for (int i = 0; i < nl; ++i) {
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      E += 0.5 * w[e] * ((s.col(i) - s.col(j)) - R[i] * (su.col(i) - su.col(j))).squaredNorm();
    }
  }
  return E;
}

void ArapSolveOptions::Validate(const std::string& prefix) const {
  if (max_iterations < 1) InvalidArgument(prefix + ".max_iterations", max_iterations, "must be >= 1");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    InvalidArgument(prefix + ".tolerance", tolerance, "must be finite and > 0");
}

const char* ToString(ArapStatus s) {
  switch (s) {
    case ArapStatus::kConverged: return "converged";
    case ArapStatus::kMaxIterations: return "max_iterations";
    case ArapStatus::kFactorizationFailed: return "factorization_failed";
    case ArapStatus::kNonFinite: return "non_finite";
  }
  return "unknown";
}

ArapSolver::ArapSolver(const LatticeModel& model, std::vector<int> fixed_nodes)
    : model_(&model), fixed_(std::move(fixed_nodes)) {
  const int nl = model.NumNodes();
  std::vector<char> seen(nl, 0);
  for (int k = 0; k < static_cast<int>(fixed_.size()); ++k) {
    const int n = fixed_[k];
    if (n < 0 || n >= nl)
      InvalidArgument("arap.fixed_nodes[" + std::to_string(k) + "]", n,
                      "must be a node index in [0, " + std::to_string(nl) + ")");
    if (seen[n])
      InvalidArgument("arap.fixed_nodes[" + std::to_string(k) + "]", n, "duplicate fixed node");
    seen[n] = 1;
  }
  elim_.Analyze(model.Laplacian(), fixed_);
  if (elim_.NumFree() == 0) {
    ok_ = true;
    return;
  }
  ldlt_.compute(elim_.FreeBlock(model.Laplacian()));
  // A component with no fixed node leaves L_ff singular; SimplicialLDLT may "succeed" with a
  // zero pivot, so also check the pivots.
  ok_ = ldlt_.info() == Eigen::Success &&
        (ldlt_.vectorD().array().abs() > 1e-12 * std::max(1.0, ldlt_.vectorD().cwiseAbs().maxCoeff())).all();
}

ArapSolveResult ArapSolver::Solve(const Points& fixed_positions, Points* s, Rotations* R,
                                  const ArapSolveOptions& options) const {
  options.Validate();
  SB_CHECK(s != nullptr);
  const LatticeModel& model = *model_;
  const int nl = model.NumNodes();
  const int nk = static_cast<int>(fixed_.size());
  if (s->cols() != nl) InvalidArgument("arap.s.cols", s->cols(), "must equal the node count " + std::to_string(nl));
  if (fixed_positions.cols() != nk)
    InvalidArgument("arap.fixed_positions.cols", fixed_positions.cols(),
                    "must equal the fixed node count " + std::to_string(nk));
  ArapSolveResult result;
  Rotations local_R;
  Rotations& Rs = R != nullptr ? *R : local_R;
  if (!fixed_positions.allFinite()) {  // leave s untouched: never write NaN into the caller's state
    result.status = ArapStatus::kNonFinite;
    return result;
  }
  for (int k = 0; k < nk; ++k) s->col(fixed_[k]) = fixed_positions.col(k);
  if (!ok_) {
    result.status = ArapStatus::kFactorizationFailed;
    return result;
  }
  if (!s->allFinite()) {
    result.status = ArapStatus::kNonFinite;
    return result;
  }
  const int nf = elim_.NumFree();
  const std::vector<int>& free_nodes = elim_.Free();
  if (nf == 0) {
    ComputeRotations(model, *s, &Rs);
    return result;
  }
  // Fixed part of the right-hand side, −L_fk s_k, is constant across iterations.
  Eigen::MatrixXd rhs_fixed;  // nf×3
  elim_.FixedRhs(model.Laplacian(), fixed_positions, &rhs_fixed);
  Points b;
  Eigen::MatrixXd rhs(nf, 3), x(nf, 3);
  result.status = ArapStatus::kMaxIterations;
  for (int it = 0; it < options.max_iterations; ++it) {
    ComputeRotations(model, *s, &Rs);
    ArapRhs(model, Rs, &b);
    for (int a = 0; a < nf; ++a) rhs.row(a) = b.col(free_nodes[a]).transpose() + rhs_fixed.row(a);
    x = ldlt_.solve(rhs);
    // Check before writing back, so a failed iteration leaves the last finite iterate in s.
    if (!x.allFinite()) {
      result.status = ArapStatus::kNonFinite;
      result.iterations = it + 1;
      return result;
    }
    double change = 0.0;
    for (int a = 0; a < nf; ++a) {
      const Vec3 p = x.row(a).transpose();
      change = std::max(change, (p - s->col(free_nodes[a])).norm());
      s->col(free_nodes[a]) = p;
    }
    result.iterations = it + 1;
    result.last_change = change;
    if (change < options.tolerance) {
      result.status = ArapStatus::kConverged;
      break;
    }
  }
  ComputeRotations(model, *s, &Rs);
  return result;
}

}  // namespace sb::lattice
