#pragma once
/// Supernodal sparse Cholesky (A = P L Lᵀ Pᵀ) for the small, fairly dense SPD matrices of the
/// exact ARAP Jacobian (H_rr on the two-ring pattern: 300–600 unknowns, ~90 factor entries per
/// column on the 8×8×3 sheet).
///
/// Why not Eigen's SimplicialLDLT: it updates one scalar column at a time with indexed
/// gathers; here consecutive columns share their row structure (3×3 node blocks, chains of
/// nodes with the same two-ring), so the factor is a few dozen dense panels. Factoring them
/// with dense kernels (in-place LLᵀ of the panel, then a rank-k update subtracted into the
/// later panels). With the hand-written AVX2+FMA kernels the whole servo step is 2.5–4× faster
/// than with the best library factorisation (Eigen Simplicial*, CHOLMOD supernodal, dense LLT)
/// on the 8×8×3, 15×3×3, 8×4×4 and 12×12×4 lattices (controller/servo/README.md).
///
/// Ordering: AMD on the graph of `block`×`block` node blocks (each node's axes consecutive).
/// Supernodes: maximal runs of columns j−1 → j with j the elimination-tree parent of j−1
/// (so every update has a place in its target panel), merged while the explicit zeros they
/// add stay ≤ `relax` per column.
///
/// Dense kernels: hand-written AVX2+FMA on raw column-major panels (src/dense_kernels.h; the
/// build stays SSE2, the kernels run where CpuHasAvx2Fma()). Without AVX2+FMA, Factor returns
/// false and the caller falls back to a library factorisation (hrr_factorization.h). The update
/// of a later panel is computed tile by tile and subtracted straight into it (no update buffer).
///
/// Deterministic: the same pattern and values give bit-identical factors (no threads).
#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <vector>

#include "softbench/common/check.h"

namespace sb::servo {

namespace detail {
struct DenseKernels;
}  // namespace detail


/// Fill-reducing ordering on the node graph: AMD over one vertex per block×block block,
/// each block's rows kept consecutive. Usable as an Eigen Simplicial* ordering policy.
/// AMD on the node graph was measured better than scalar AMD on the expanded pattern (volume
/// factorisation ~15–25% faster, rope and sheet unchanged) and is cheaper to compute.
template <int Block>
struct BlockAmdOrdering {
  using PermutationType = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;
  template <typename MatrixType>
  void operator()(const MatrixType& A, PermutationType& perm) const {
    const int n = static_cast<int>(A.rows());
    const int nb = n / Block;
    SB_CHECK(A.cols() == n && Block * nb == n);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(A.nonZeros()));
    for (int c = 0; c < A.outerSize(); ++c)
      for (typename MatrixType::InnerIterator it(A, c); it; ++it)
        t.emplace_back(static_cast<int>(it.row()) / Block, c / Block, 1.0);
    Eigen::SparseMatrix<double> B(nb, nb);
    B.setFromTriplets(t.begin(), t.end());
    PermutationType pb;
    Eigen::AMDOrdering<int>()(B, pb);
    perm.resize(n);
    for (int i = 0; i < nb; ++i)
      for (int k = 0; k < Block; ++k) perm.indices()(Block * i + k) = Block * pb.indices()(i) + k;
  }
};

class SupernodalCholesky {
 public:
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  SupernodalCholesky();
  /// Whether this CPU runs the factorisation (AVX2+FMA); else Factor always returns false.
  static bool Available();

  /// Symbolic analysis. A: square, n divisible by 3 (node blocks), symmetric pattern with at
  /// least its lower triangle (r >= c) stored (the upper one may be stored too; it is ignored).
  /// Only the pattern is read. `relax` >= 0: explicit zeros allowed per column when merging.
  void Analyze(const Eigen::SparseMatrix<double>& A, int relax = 8);
  /// Numeric factorisation of A, which must have the analysed pattern (only the lower
  /// triangle's values are read). false (factors invalid) if A is not numerically positive
  /// definite or not finite, or the CPU lacks AVX2+FMA (Available()).
  bool Factor(const Eigen::SparseMatrix<double>& A);
  /// X = A⁻¹ B for all columns of B at once. Precondition: the last Factor() returned true.
  RowMajorMatrix Solve(const RowMajorMatrix& B) const;

  bool Analyzed() const { return n_ > 0; }
  int Size() const { return n_; }
  int NumSupernodes() const { return static_cast<int>(first_.size()) - 1; }
  /// Stored factor entries (dense panels, including their explicit zeros).
  long PanelEntries() const;

 private:
  struct Panel {
    int first = 0, cols = 0;   // columns [first, first + cols) of the permuted matrix
    std::vector<int> rows;     // permuted row indices, ascending; rows[0..cols) are the columns
    Eigen::MatrixXd L;         // rows.size() × cols, column-major
    // Scatter targets of this panel's update, one segment per later panel t: update columns
    // [c0, c1) of the below-diagonal rows go into panel t; pos[k] = local row in t of rows[cols + c0 + k].
    struct Target {
      int panel, c0, c1;
      std::vector<int> pos;
      std::vector<long> col;  // col[q]: offset in t's L of the column of row rows[cols + c0 + q]
    };
    std::vector<Target> targets;
  };
  int n_ = 0;
  std::vector<int> perm_;   // perm_[old] = new
  std::vector<int> first_;  // panel p covers columns [first_[p], first_[p+1])
  std::vector<Panel> panels_;
  std::vector<int> a_src_;              // value index in A (lower triangle entries)
  std::vector<std::pair<int, int>> a_dst_;  // (panel, offset in its L)
  std::vector<double*> dst_;  // workspace: target column pointers of one update, sized in Analyze()
  const detail::DenseKernels* kernels_;  // nullptr without AVX2+FMA
};

}  // namespace sb::servo
