#pragma once
/// Newton-type solve of the ARAP gradient equations on a node subset: find s_r (r = the
/// nodes not held fixed) with g_r(s) = target_r, g = L s − b(R(s)) the ARAP gradient of
/// arap_hessian.h (R optimal for s), the other nodes fixed at their given positions.
///
/// Why: the flip-flop ArapSolver converges linearly and stops on a step size, which on a
/// rope takes thousands of iterations and says little about the residual. This solver uses
/// the exact Hessian H_rr of one point as a fixed iteration matrix (chord method: linear
/// convergence with a tiny rate near that point) and stops on the residual itself, so a
/// result is either converged to `tolerance` or flagged. Its fixed point depends only on g;
/// H_rr only sets the speed (a wrong H_rr slows or stops convergence, it cannot move the
/// answer).
///
/// Used with target = 0 to polish an ARAP equilibrium, and with target = g_r(s^c) for a
/// numeric derivative at s^c that differentiates the same linearisation as "exact"
/// (NumericMethod::kFixedResidual in jacobian.h).
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "softbench/lattice/arap.h"

namespace sb::servo {

struct ResidualSolveOptions {
  int max_iterations = 50;   ///< chord iterations (refactor at the iterate after each 10).
  double tolerance = 1e-12;  ///< stop when max over r nodes of |g_r − target_r| < tolerance [m].
  void Validate(const std::string& prefix = "residual_solve") const;
};

struct ResidualSolveResult {
  bool converged = false;
  int iterations = 0;
  double residual = std::numeric_limits<double>::infinity();  ///< max |g_r − target_r| at the end [m]
};

class ResidualSolver {
 public:
  /// nodes_r: the nodes solved for (every other node stays where it is given).
  ResidualSolver(const lattice::LatticeModel& model, std::vector<int> nodes_r);
  ~ResidualSolver();

  /// Factors H_rr at (s, R optimal for s). false if H is not finite or H_rr is singular.
  bool Factor(const Points& s);
  /// Solves g_r(s) = target_r from *s (in/out, 3×nl; non-r columns untouched) with the last
  /// factorisation (Factor must have succeeded). target: 3×nl, only r columns are read.
  ResidualSolveResult Solve(const Points& target, Points* s, const ResidualSolveOptions& o = {});
  /// g(s) (3×nl) with R optimal for s.
  Points Gradient(const Points& s) const;

 private:
  const lattice::LatticeModel* model_;
  std::vector<int> r_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb::servo
