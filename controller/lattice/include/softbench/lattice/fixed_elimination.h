#pragma once
/// Elimination of fixed ("known", "handle") nodes from a lattice system A s = b (the role of
/// libigl's min_quad_with_fixed): with the nodes split into free f and fixed k,
///     A_ff s_f = b_f − A_fk s_k,
/// so the caller factors the free block A_ff once and solves it for every right-hand side
/// (the flip-flop's iterations), adding the fixed-node coupling −A_fk s_k. Shared by the ARAP
/// solve (arap.h) and the tracker's lattice fit, which differ in their matrix (L, or Γ L + λ BᵀB
/// re-assembled into L's pattern every frame) and in their factorisation (a const
/// SimplicialLDLT, or a selectable SparseSolver), so the factorisation stays with them.
///
/// Units: whatever A and s carry (the lattice systems: A in [1], s in [m]). Rows and columns of
/// A are node indices; s is 3×nl (x, y, z per node), the free system nf×3.
/// Why the coupling is summed by node index: the fixed list comes in the caller's order (the
/// grippers' nodes, not sorted), and summing in node order makes −A_fk s_k independent of it.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "softbench/lattice/lattice.h"

namespace sb::lattice {

class FixedElimination {
 public:
  /// Splits the nodes of A (n×n, compressed column-major, square; any values, only the pattern
  /// is read) into free nodes (ascending) and the given fixed nodes, and builds the pattern of
  /// A_ff. Precondition: `fixed` distinct and in [0, n) (callers validate, naming their field).
  void Analyze(const Eigen::SparseMatrix<double>& A, const std::vector<int>& fixed);

  /// A_ff with the values of A (same pattern as analysed): rows and columns in the order of Free().
  const Eigen::SparseMatrix<double>& FreeBlock(const Eigen::SparseMatrix<double>& A);
  /// The last FreeBlock(A) (values zero before the first call).
  const Eigen::SparseMatrix<double>& FreeBlock() const { return A_ff_; }

  /// rhs (resized to nf×3) = −A_fk s_k, s_k (3×|fixed|) in the order of Fixed(). Each row sums
  /// its fixed neighbours in ascending node index, whatever the order of Fixed().
  void FixedRhs(const Eigen::SparseMatrix<double>& A, const Points& fixed_positions, Eigen::MatrixXd* rhs) const;

  const std::vector<int>& Fixed() const { return fixed_; }
  const std::vector<int>& Free() const { return free_; }
  int NumFree() const { return static_cast<int>(free_.size()); }

 private:
  std::vector<int> fixed_, free_;
  Eigen::SparseMatrix<double> A_ff_;
  std::vector<int> ff_pos_;              // value index in A -> in A_ff_ (or −1)
  std::vector<std::array<int, 3>> fk_;   // (free row, fixed slot, value index in A), by column of A
  Eigen::Index nnz_ = 0;                 // A's nonzeros at Analyze (the pattern check)
};

}  // namespace sb::lattice
