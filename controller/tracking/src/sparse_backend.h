#pragma once
// Private: the selectable sparse backends behind one small interface. Analyze once per
// sparsity pattern, Factorize once per frame, Solve in every flip-flop iteration.
#include <Eigen/SparseCore>
#include <memory>

#include "softbench/tracking/lattice_fit.h"

namespace sb::tracking {

class SparseSolver {
 public:
  virtual ~SparseSolver() = default;
  virtual bool Analyze(const Eigen::SparseMatrix<double>& A) = 0;
  virtual bool Factorize(const Eigen::SparseMatrix<double>& A) = 0;
  /// x (n×3) = A⁻¹ b; false on a failed or non-finite solve.
  virtual bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) = 0;
};

/// backend must not be kAuto. Throws std::invalid_argument if the backend cannot solve the
/// system (Cholesky with a non-symmetric matrix).
std::unique_ptr<SparseSolver> MakeSparseSolver(SparseBackend backend, bool symmetric);

// Implemented in sparse_backend_suitesparse.cpp (the only TU that includes SuiteSparse).
std::unique_ptr<SparseSolver> MakeCholmodSolver();
std::unique_ptr<SparseSolver> MakeKluSolver();
std::unique_ptr<SparseSolver> MakeUmfpackSolver();

}  // namespace sb::tracking
