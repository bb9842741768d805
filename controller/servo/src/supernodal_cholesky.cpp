#include "softbench/servo/supernodal_cholesky.h"

#include <algorithm>
#include <cmath>

#include "dense_kernels.h"

namespace sb::servo {

namespace {

int LocalRow(const std::vector<int>& rows, int global) {
  const auto it = std::lower_bound(rows.begin(), rows.end(), global);
  SB_CHECK(it != rows.end() && *it == global);
  return static_cast<int>(it - rows.begin());
}

}  // namespace

SupernodalCholesky::SupernodalCholesky() : kernels_(detail::Avx2Kernels()) {}

bool SupernodalCholesky::Available() { return detail::Avx2Kernels() != nullptr; }

void SupernodalCholesky::Analyze(const Eigen::SparseMatrix<double>& A, int relax) {
  const int n = static_cast<int>(A.rows());
  SB_CHECK(n > 0 && A.cols() == n && n % 3 == 0 && relax >= 0);
  BlockAmdOrdering<3>::PermutationType P;
  BlockAmdOrdering<3>()(A, P);
  // Like Eigen's Simplicial* classes: the ordering gives P⁻¹ (new -> old); perm_ is old -> new.
  perm_.resize(n);
  for (int k = 0; k < n; ++k) perm_[P.indices()(k)] = k;

  // Row k of the permuted lower triangle: the columns j < k with a nonzero (k, j).
  std::vector<std::vector<int>> row_cols(n);
  for (int c = 0; c < A.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
      int i = perm_[it.row()], j = perm_[c];
      if (i == j) continue;
      if (i < j) std::swap(i, j);
      row_cols[i].push_back(j);
    }
  // Elimination tree (Liu, with path compression), then the row structure of each column of L:
  // row k of L is the union of the tree paths from each j in row_cols[k] up to k.
  std::vector<int> parent(n, -1), ancestor(n, -1), mark(n, -1);
  for (int k = 0; k < n; ++k)
    for (int j : row_cols[k])
      while (j != -1 && j < k) {
        const int next = ancestor[j];
        ancestor[j] = k;
        if (next == -1) parent[j] = k;
        j = next;
      }
  std::vector<std::vector<int>> col_rows(n);  // rows i > j of column j, ascending
  for (int k = 0; k < n; ++k) {
    mark[k] = k;
    for (int j : row_cols[k])
      for (int i = j; mark[i] != k; i = parent[i]) {
        col_rows[i].push_back(k);
        mark[i] = k;
      }
  }

  // Supernodes along parent chains. With parent(j−1) = j, struct(j−1) \ {j} ⊆ struct(j), so a
  // panel [f, l) stores rows [f, l) ∪ struct(l−1), and every row pair of its update lies in
  // the structure of a later column: each update entry has a slot in its target panel.
  first_.assign(1, 0);
  long actual = static_cast<long>(col_rows[0].size()) + 1;
  for (int j = 1; j < n; ++j) {
    const int f = first_.back();
    bool merge = parent[j - 1] == j;
    if (merge) {
      const long cols = j - f + 1, m = static_cast<long>(col_rows[j].size());
      const long stored = cols * (cols + 1) / 2 + cols * m;
      const long act = actual + m + 1;
      merge = stored - act <= static_cast<long>(relax) * cols;
      if (merge) actual = act;
    }
    if (!merge) {
      first_.push_back(j);
      actual = static_cast<long>(col_rows[j].size()) + 1;
    }
  }
  first_.push_back(n);
  const int np = NumSupernodes();
  std::vector<int> super_of(n);
  panels_.assign(np, Panel{});
  for (int p = 0; p < np; ++p) {
    Panel& P = panels_[p];
    P.first = first_[p];
    P.cols = first_[p + 1] - first_[p];
    for (int c = P.first; c < P.first + P.cols; ++c) {
      P.rows.push_back(c);
      super_of[c] = p;
    }
    const auto& below = col_rows[P.first + P.cols - 1];
    P.rows.insert(P.rows.end(), below.begin(), below.end());
    P.L.setZero(static_cast<Eigen::Index>(P.rows.size()), P.cols);
  }
  size_t max_width = 0;
  for (Panel& P : panels_) {
    const int m = static_cast<int>(P.rows.size()) - P.cols;
    const int* below = P.rows.data() + P.cols;
    for (int c0 = 0; c0 < m;) {
      const int t = super_of[below[c0]];
      int c1 = c0;
      while (c1 < m && super_of[below[c1]] == t) ++c1;
      Panel::Target tg{t, c0, c1, {}, {}};
      max_width = std::max(max_width, static_cast<size_t>(c1 - c0));
      for (int r = c0; r < m; ++r) tg.pos.push_back(LocalRow(panels_[t].rows, below[r]));
      const Panel& T = panels_[t];
      for (int q = c0; q < c1; ++q) tg.col.push_back(static_cast<long>(below[q] - T.first) * static_cast<long>(T.rows.size()));
      P.targets.push_back(std::move(tg));
      c0 = c1;
    }
  }
  dst_.assign(max_width, nullptr);  // no allocation in Factor()
  a_src_.clear();
  a_dst_.clear();
  for (int c = 0; c < A.outerSize(); ++c)
    for (int k = A.outerIndexPtr()[c]; k < A.outerIndexPtr()[c + 1]; ++k) {
      const int r = A.innerIndexPtr()[k];
      if (r < c) continue;
      int i = perm_[r], j = perm_[c];
      if (i < j) std::swap(i, j);
      const Panel& P = panels_[super_of[j]];
      a_src_.push_back(k);
      a_dst_.emplace_back(super_of[j], (j - P.first) * static_cast<int>(P.rows.size()) + LocalRow(P.rows, i));
    }
  n_ = n;
}

long SupernodalCholesky::PanelEntries() const {
  long e = 0;
  for (const Panel& P : panels_) e += static_cast<long>(P.L.size());
  return e;
}

bool SupernodalCholesky::Factor(const Eigen::SparseMatrix<double>& A) {
  SB_CHECK(n_ > 0 && A.rows() == n_ && A.cols() == n_);
  if (kernels_ == nullptr) return false;  // no AVX2+FMA: the caller's fall-back factors A
  for (Panel& P : panels_) P.L.setZero();
  const double* v = A.valuePtr();
  for (size_t k = 0; k < a_src_.size(); ++k) {
    const double x = v[a_src_[k]];
    if (!std::isfinite(x)) return false;
    panels_[a_dst_[k].first].L.data()[a_dst_[k].second] += x;
  }
  const detail::DenseKernels& K = *kernels_;
  for (Panel& P : panels_) {
    const int k = P.cols, ld = static_cast<int>(P.L.rows()), m = ld - k;
    double* a = P.L.data();
    if (!K.panel_factor(a, ld, ld, k)) return false;
    // Right-looking: subtract L21 L21ᵀ from the later panels, one target panel at a time
    // (its columns are a contiguous run [c0, c1) of this panel's below-diagonal rows).
    for (const Panel::Target& tg : P.targets) {
      double* t = panels_[tg.panel].L.data();
      const int w = tg.c1 - tg.c0;
      for (int q = 0; q < w; ++q) dst_[q] = t + tg.col[q];
      K.update_scatter(a + k + tg.c0, ld, k, m - tg.c0, w, tg.pos.data(), dst_.data());
    }
  }
  return true;
}

SupernodalCholesky::RowMajorMatrix SupernodalCholesky::Solve(const RowMajorMatrix& B) const {
  SB_CHECK(n_ > 0 && B.rows() == n_ && kernels_ != nullptr);
  const int nrhs = static_cast<int>(B.cols());
  // Row-major work copy with the row length padded to a multiple of 4 (zero columns), so the
  // kernels need no tail handling.
  const int ldy = (nrhs + 3) / 4 * 4;
  RowMajorMatrix Y = RowMajorMatrix::Zero(n_, ldy);
  for (int i = 0; i < n_; ++i) Y.row(perm_[i]).head(nrhs) = B.row(i);
  double* y = Y.data();
  const detail::DenseKernels& K = *kernels_;
  for (const Panel& P : panels_) {  // L y = b
    const int k = P.cols, ld = static_cast<int>(P.L.rows());
    K.solve_forward(P.L.data(), ld, k, ld - k, P.rows.data() + k, y, y + static_cast<long>(P.first) * ldy, ldy);
  }
  for (auto it = panels_.rbegin(); it != panels_.rend(); ++it) {  // Lᵀ x = y
    const Panel& P = *it;
    const int k = P.cols, ld = static_cast<int>(P.L.rows());
    K.solve_backward(P.L.data(), ld, k, ld - k, P.rows.data() + k, y, y + static_cast<long>(P.first) * ldy, ldy);
  }
  RowMajorMatrix X(n_, nrhs);
  for (int i = 0; i < n_; ++i) X.row(i) = Y.row(perm_[i]).head(nrhs);
  return X;
}

}  // namespace sb::servo
