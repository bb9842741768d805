#include "sparse_backend.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include "softbench/common/check.h"

namespace sb::tracking {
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
    return (D.array() > 1e-12 * std::max(1.0, dmax)).all();
  }
  bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) override {
    *x = s_.solve(b);
    return s_.info() == Eigen::Success && x->allFinite();
  }

 private:
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> s_;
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

std::unique_ptr<SparseSolver> MakeSparseSolver(SparseBackend backend, bool symmetric) {
  if (!symmetric && (backend == SparseBackend::kEigenLdlt || backend == SparseBackend::kCholmod))
    InvalidArgument("fit.backend", ToString(backend), "a Cholesky backend needs fit.system = symmetric");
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

}  // namespace sb::tracking
