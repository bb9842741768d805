#include "softbench/lattice/sparse_backend.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <cmath>
#include <vector>

#include "softbench/common/check.h"
#include "sparse_backend_impl.h"

namespace sb::lattice {
namespace {

// SimplicialLDLT may report success on a singular matrix with a zero pivot: check D too.
class EigenLdlt final : public SparseSolver {
 public:
  bool Analyze(const Eigen::SparseMatrix<double>& A) override {
    s_.analyzePattern(A);
    return s_.info() == Eigen::Success;
  }
  bool Factorize(const Eigen::SparseMatrix<double>& A) override {
    s_.factorize(A);
    if (s_.info() != Eigen::Success) return false;
    const auto D = s_.vectorD();
    const double dmax = D.cwiseAbs().maxCoeff();
    if (!(D.array() > 1e-12 * std::max(1.0, dmax)).all()) return false;
    inv_d_ = D.cwiseInverse();
    return true;
  }
  // x = Pᵀ L⁻ᵀ D⁻¹ L⁻¹ P b, the steps of Eigen's SimplicialLDLT::solve on the same factor, but
  // the three right-hand sides (x, y, z of every node) are carried together in one row-major
  // buffer: each entry of L is read once per substitution instead of once per column, and
  // the three updates are contiguous. Same operations per column as Eigen's, so equal up to
  // the diagonal (multiplied by 1/d here, as Eigen's asDiagonal().inverse() does).
  bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) override {
    if (b.cols() != 3) {  // the tracker always solves for x, y, z; anything else: Eigen's path
      *x = s_.solve(b);
      return s_.info() == Eigen::Success && x->allFinite();
    }
    if (s_.info() != Eigen::Success) return false;
    const int n = static_cast<int>(b.rows());
    const auto& L = s_.matrixL().nestedExpression();  // strictly lower part, unit diagonal implied
    const bool perm = s_.permutationP().size() == n;  // empty: no ordering (identity)
    const int* P = s_.permutationP().indices().data();
    const int* outer = L.outerIndexPtr();
    const int* inner = L.innerIndexPtr();
    const double* val = L.valuePtr();
    buf_.resize(3 * static_cast<size_t>(n));
    double* y = buf_.data();
    for (int i = 0; i < n; ++i) {
      const int pi = perm ? P[i] : i;  // (P b) row P[i] = b row i
      y[3 * pi] = b(i, 0), y[3 * pi + 1] = b(i, 1), y[3 * pi + 2] = b(i, 2);
    }
    for (int c = 0; c < n; ++c) {  // L y' = y, column by column (forward)
      const double y0 = y[3 * c], y1 = y[3 * c + 1], y2 = y[3 * c + 2];
      for (int p = outer[c]; p < outer[c + 1]; ++p) {
        double* r = y + 3 * inner[p];
        const double l = val[p];
        r[0] -= l * y0, r[1] -= l * y1, r[2] -= l * y2;
      }
    }
    for (int i = 0; i < n; ++i) {
      const double d = inv_d_[i];
      y[3 * i] *= d, y[3 * i + 1] *= d, y[3 * i + 2] *= d;
    }
    for (int c = n - 1; c >= 0; --c) {  // Lᵀ y' = y: row c of Lᵀ is column c of L (backward)
      double y0 = y[3 * c], y1 = y[3 * c + 1], y2 = y[3 * c + 2];
      for (int p = outer[c]; p < outer[c + 1]; ++p) {
        const double* r = y + 3 * inner[p];
        const double l = val[p];
        y0 -= l * r[0], y1 -= l * r[1], y2 -= l * r[2];
      }
      y[3 * c] = y0, y[3 * c + 1] = y1, y[3 * c + 2] = y2;
    }
    if (x->rows() != n || x->cols() != 3) x->resize(n, 3);
    bool finite = true;
    for (int k = 0; k < n; ++k) {  // Pᵀ: x row k = y row P[k]
      const double* r = y + 3 * (perm ? P[k] : k);
      (*x)(k, 0) = r[0], (*x)(k, 1) = r[1], (*x)(k, 2) = r[2];
      finite = finite && std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]);
    }
    return finite;
  }

 private:
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> s_;
  Eigen::VectorXd inv_d_;
  std::vector<double> buf_;  // row-major n×3 work vector, reused across solves
};

class EigenLu final : public SparseSolver {
 public:
  bool Analyze(const Eigen::SparseMatrix<double>& A) override {
    s_.analyzePattern(A);
    return true;
  }
  bool Factorize(const Eigen::SparseMatrix<double>& A) override {
    s_.factorize(A);
    return s_.info() == Eigen::Success;
  }
  bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) override {
    *x = s_.solve(b);
    return s_.info() == Eigen::Success && x->allFinite();
  }

 private:
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> s_;
};

}  // namespace

const char* ToString(SparseBackend b) {
  switch (b) {
    case SparseBackend::kAuto: return "auto";
    case SparseBackend::kEigenLdlt: return "eigen_ldlt";
    case SparseBackend::kCholmod: return "cholmod";
    case SparseBackend::kEigenLu: return "eigen_lu";
    case SparseBackend::kKlu: return "klu";
    case SparseBackend::kUmfpack: return "umfpack";
  }
  return "unknown";
}

SparseBackend ParseSparseBackend(const std::string& name, const std::string& field) {
  for (SparseBackend b : {SparseBackend::kAuto, SparseBackend::kEigenLdlt, SparseBackend::kCholmod,
                          SparseBackend::kEigenLu, SparseBackend::kKlu, SparseBackend::kUmfpack})
    if (name == ToString(b)) return b;
  InvalidArgument(field, name, "must be auto, eigen_ldlt, cholmod, eigen_lu, klu or umfpack");
}

std::unique_ptr<SparseSolver> MakeSparseSolver(SparseBackend backend, bool symmetric, const std::string& field) {
  if (!symmetric && IsCholesky(backend))
    InvalidArgument(field, ToString(backend), "a Cholesky backend needs a symmetric system (fit.system = symmetric)");
  switch (backend) {
    case SparseBackend::kEigenLdlt: return std::make_unique<EigenLdlt>();
    case SparseBackend::kEigenLu: return std::make_unique<EigenLu>();
    case SparseBackend::kCholmod: return MakeCholmodSolver();
    case SparseBackend::kKlu: return MakeKluSolver();
    case SparseBackend::kUmfpack: return MakeUmfpackSolver();
    case SparseBackend::kAuto: break;
  }
  SB_CHECK_MSG(false, "MakeSparseSolver: unresolved backend " << static_cast<int>(backend));
}

}  // namespace sb::lattice
