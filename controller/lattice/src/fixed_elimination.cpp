// Fixed-node elimination: the free×free pattern, the value maps from A, and the fixed-node
// coupling of the right-hand side.
#include "softbench/lattice/fixed_elimination.h"

#include <algorithm>

#include "softbench/common/check.h"

namespace sb::lattice {

void FixedElimination::Analyze(const Eigen::SparseMatrix<double>& A, const std::vector<int>& fixed) {
  SB_CHECK(A.isCompressed() && A.rows() == A.cols());
  const int n = static_cast<int>(A.rows());
  // slot[i]: row in the free system, or −(k+1) for fixed slot k.
  std::vector<int> slot(n, 0);
  for (size_t k = 0; k < fixed.size(); ++k) {
    SB_CHECK(fixed[k] >= 0 && fixed[k] < n && slot[fixed[k]] == 0);
    slot[fixed[k]] = -static_cast<int>(k) - 1;
  }
  fixed_ = fixed;
  free_.clear();
  for (int i = 0; i < n; ++i)
    if (slot[i] >= 0) {
      slot[i] = static_cast<int>(free_.size());
      free_.push_back(i);
    }
  const int nf = static_cast<int>(free_.size());
  const int* outer = A.outerIndexPtr();
  const int* inner_a = A.innerIndexPtr();
  std::vector<Eigen::Triplet<double>> trip;
  ff_pos_.assign(A.nonZeros(), -1);
  fk_.clear();
  for (int c = 0; c < n; ++c)
    for (int p = outer[c]; p < outer[c + 1]; ++p) {
      const int r = inner_a[p];
      if (slot[r] < 0) continue;
      if (slot[c] >= 0) trip.emplace_back(slot[r], slot[c], 0.0);
      else fk_.push_back({slot[r], -slot[c] - 1, p});
    }
  A_ff_.resize(nf, nf);
  A_ff_.setFromTriplets(trip.begin(), trip.end());
  A_ff_.makeCompressed();
  for (int c = 0; c < n; ++c) {
    if (slot[c] < 0) continue;
    for (int p = outer[c]; p < outer[c + 1]; ++p) {
      const int r = inner_a[p];
      if (slot[r] < 0) continue;
      const int fc = slot[c], fr = slot[r];
      const int* inner = A_ff_.innerIndexPtr();
      const int* it = std::lower_bound(inner + A_ff_.outerIndexPtr()[fc], inner + A_ff_.outerIndexPtr()[fc + 1], fr);
      ff_pos_[p] = static_cast<int>(it - inner);
    }
  }
  nnz_ = A.nonZeros();
}

const Eigen::SparseMatrix<double>& FixedElimination::FreeBlock(const Eigen::SparseMatrix<double>& A) {
  SB_CHECK(A.isCompressed() && A.nonZeros() == nnz_);
  const double* Av = A.valuePtr();
  double* Affv = A_ff_.valuePtr();
  for (Eigen::Index p = 0; p < nnz_; ++p)
    if (ff_pos_[p] >= 0) Affv[ff_pos_[p]] = Av[p];
  return A_ff_;
}

void FixedElimination::FixedRhs(const Eigen::SparseMatrix<double>& A, const Points& fixed_positions,
                                Eigen::MatrixXd* rhs) const {
  SB_CHECK(rhs != nullptr && A.isCompressed() && A.nonZeros() == nnz_);
  SB_CHECK(fixed_positions.rows() == 3 && fixed_positions.cols() == static_cast<Eigen::Index>(fixed_.size()));
  rhs->setZero(NumFree(), 3);
  // fk_ runs over A's columns in order, so every row meets its fixed nodes by ascending index.
  const double* Av = A.valuePtr();
  for (const auto& f : fk_) rhs->row(f[0]) -= Av[f[2]] * fixed_positions.col(f[1]).transpose();
}

}  // namespace sb::lattice
