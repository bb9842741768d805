// The only translation unit that includes SuiteSparse (CHOLMOD, KLU, UMFPACK) headers.
#include <Eigen/CholmodSupport>
#include <Eigen/KLUSupport>
#include <Eigen/UmfPackSupport>

#include "sparse_backend_impl.h"

namespace sb::lattice {
namespace {

template <class Solver>
class Wrapped final : public SparseSolver {
 public:
  bool Analyze(const Eigen::SparseMatrix<double>& A) override {
    s_.analyzePattern(A);
    return s_.info() == Eigen::Success;
  }
  bool Factorize(const Eigen::SparseMatrix<double>& A) override {
    s_.factorize(A);
    return s_.info() == Eigen::Success;
  }
  bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) override {
    *x = s_.solve(b);
    return s_.info() == Eigen::Success && x->allFinite();
  }

 protected:
  Solver s_;
};

}  // namespace

std::unique_ptr<SparseSolver> MakeCholmodSolver() {
  return std::make_unique<Wrapped<Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>>>();
}
std::unique_ptr<SparseSolver> MakeKluSolver() { return std::make_unique<Wrapped<Eigen::KLU<Eigen::SparseMatrix<double>>>>(); }
std::unique_ptr<SparseSolver> MakeUmfpackSolver() {
  return std::make_unique<Wrapped<Eigen::UmfPackLU<Eigen::SparseMatrix<double>>>>();
}

}  // namespace sb::lattice
