#pragma once
/// Exact second-order ARAP quantities (docs/math.md), used by the "exact" Jacobian.
///
/// With F_i = Σ_j w_ij e_ij e^u_ijᵀ and the polar decomposition F_i = R_i P_i, a variation ds
/// rotates R_i by dR_i = R_i [ω_i]× with
///     ω_i = 2 (tr(P_i) I − P_i)⁻¹ axial(skew(R_iᵀ dF_i)),   skew(X) = (X − Xᵀ)/2,
///         = K_i B_i ds,   K_i = (tr(P_i) I − P_i)⁻¹,
///     B_i ds = Σ_j w_ij [e^u_ij]× R_iᵀ (ds_i − ds_j).
/// (Verified against finite differences on SO(3) in tests/controller/servo.)
/// The gradient g = L s − b(s) (½ ∂E/∂s) then has the symmetric Jacobian
///     H = ∂g/∂s = L ⊗ I − ½ Σ_i B_iᵀ K_i B_i          (3nl × 3nl, node-major: row 3k + axis)
/// i.e. db_k = −Σ_j (w_kj/2)(R_k [e^u_kj]× ω_k + R_j [e^u_kj]× ω_j).
/// Valid where tr(P_i) I − P_i is invertible (no one-ring collapsed to a line or worse).
#include <Eigen/SparseCore>
#include <vector>

#include "softbench/lattice/arap.h"

namespace sb::servo {

/// ω (3×nl) of all nodes for the variation ds (3×nl), at shape s with its optimal rotations R.
/// Returns false (ω zeroed at that node) where tr(P)I − P is singular.
bool RotationVelocity(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R,
                      const Points& ds, Points* omega);

/// The gradient g = L s − b(R) as a 3×nl matrix (½ ∂E/∂s with R optimal for s).
Points ArapGradient(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R);

/// Assembles H on a fixed two-ring sparsity pattern computed once from the model, so callers
/// can precompute sub-matrix index maps and reuse symbolic factorisations.
class ArapHessian {
 public:
  explicit ArapHessian(const lattice::LatticeModel& model);
  /// Fills the values of H at (s, R). Returns false if a node's tr(P)I − P is singular or the
  /// result is non-finite (H then holds what was computed; do not factor it).
  bool Assemble(const Points& s, const lattice::Rotations& R);
  /// Same pattern, rotations frozen: H = L ⊗ I.
  void AssembleLaplacian();
  const Eigen::SparseMatrix<double>& H() const { return H_; }

 private:
  const lattice::LatticeModel* model_;
  Eigen::SparseMatrix<double> H_;
  // For node i with one-ring K_i = {i} ∪ N_i (a: position in K_i), block_pos_[ring_off_[i] + a·d_i + b]
  // is the value index of entry (row 0, col 0) of block (K_i[a], K_i[b]); entry (r, c) is at
  // + col_stride·c + r where col_stride is the column length of the block column.
  std::vector<int> ring_off_;
  std::vector<int> block_pos_;
  std::vector<int> col_len_;  // per node: number of rows (3 × two-ring size) in its columns.
  std::vector<int> diag_pos_;  // per node: value index of the diagonal block's (0,0).
  std::vector<double> lap_;  // the values of L ⊗ I on the pattern (copied, not re-summed, per frame)
  std::vector<double> beta_, T_;  // per-node workspace: rows of β_a and T_b padded to 4
  std::vector<int> stride_;
};

}  // namespace sb::servo
