#pragma once
/// The ARAP core shared by the tracker (paper §IV-D), the Jacobians (§V-A), the ARAP
/// "plant" used in closed-loop tests and the planner.
///
/// Energy (Sorkine & Alexa 2007) over the lattice graph, e_ij = s_i − s_j, e^u_ij = s^u_i − s^u_j:
///     E(s) = Σ_i Σ_{j∈N_i} (w_ij / 2) ‖e_ij − R_i e^u_ij‖²
/// with R_i the optimal rotation of node i's one-ring. Its gradient is
///     ∂E/∂s = 2 (L s − b),   b_i = Σ_{j∈N_i} (w_ij / 2)(R_i + R_j) e^u_ij      (paper eq. 3, 7)
#include <Eigen/SparseCholesky>
#include <vector>

#include "softbench/lattice/fixed_elimination.h"
#include "softbench/lattice/lattice.h"

namespace sb::lattice {

using Rotations = std::vector<Mat3>;

/// R_i = argmin over SO(3) of Σ_j w_ij ‖e_ij − R e^u_ij‖², i.e. the polar factor of
/// F_i = Σ_j w_ij e_ij e^u_ijᵀ (SVD with the reflection fixed). R is resized to nl.
void ComputeRotations(const LatticeModel& model, const Points& s, Rotations* R);

/// b (3×nl) of eq. (3) from the rotations. b is resized to 3×nl.
void ArapRhs(const LatticeModel& model, const Rotations& R, Points* b);

/// E(s) with the given rotations (pass ComputeRotations(s) for the true ARAP energy).
double ArapEnergy(const LatticeModel& model, const Points& s, const Rotations& R);

struct ArapSolveOptions {
  int max_iterations = 200;  ///< flip-flop cap.
  double tolerance = 1e-12;  ///< stop when max_i ‖Δs_i‖ < tolerance [m].
  void Validate(const std::string& prefix = "arap") const;
};

enum class ArapStatus { kConverged, kMaxIterations, kFactorizationFailed, kNonFinite };
const char* ToString(ArapStatus s);

struct ArapSolveResult {
  ArapStatus status = ArapStatus::kConverged;
  int iterations = 0;
  double last_change = 0.0;  ///< max node displacement of the last iteration [m].
};

/// Pure-ARAP solve with a fixed set of known ("handle") nodes: minimises E(s) over the other
/// nodes by flip-flop (rotations by SVD, then the linear solve L_ff s_f = b_f − L_fk s_k,
/// fixed_elimination.h).
/// The factorisation of L_ff is done once in the constructor and reused.
/// Precondition: every connected component of the lattice has at least one fixed node
/// (otherwise L_ff is singular: kFactorizationFailed).
class ArapSolver {
 public:
  ArapSolver(const LatticeModel& model, std::vector<int> fixed_nodes);

  /// s: in = initial guess (3×nl; the fixed columns are overwritten by fixed_positions),
  ///    out = the equilibrium. fixed_positions: 3×|fixed_nodes| in the order given.
  /// R (optional): out = the rotations at the returned s.
  ArapSolveResult Solve(const Points& fixed_positions, Points* s, Rotations* R = nullptr,
                        const ArapSolveOptions& options = {}) const;

  const std::vector<int>& FixedNodes() const { return fixed_; }
  const std::vector<int>& FreeNodes() const { return elim_.Free(); }

 private:
  const LatticeModel* model_;
  std::vector<int> fixed_;
  FixedElimination elim_;  // L_ff (factored in ldlt_) and the coupling −L_fk s_k
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  bool ok_ = false;
};

}  // namespace sb::lattice
