#pragma once
/// The selectable sparse linear solvers of the lattice systems (the tracker's fit, the ARAP
/// solve) behind one small interface: Analyze once per sparsity pattern, Factorize once per
/// matrix, Solve for every right-hand side (the flip-flop's iterations).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace sb::lattice {

enum class SparseBackend {
  kAuto,         ///< resolved by the caller to the measured fastest for its system
  kEigenLdlt,    ///< Eigen::SimplicialLDLT (symmetric only)
  kCholmod,      ///< SuiteSparse CHOLMOD simplicial LDLᵀ via Eigen::CholmodSimplicialLDLT (symmetric only)
  kEigenLu,      ///< Eigen::SparseLU, COLAMD ordering
  kKlu,          ///< SuiteSparse KLU
  kUmfpack,      ///< SuiteSparse UMFPACK
};
/// "auto", "eigen_ldlt", "cholmod", "eigen_lu", "klu", "umfpack".
const char* ToString(SparseBackend b);
/// Inverse of ToString; throws std::invalid_argument naming `field` otherwise.
SparseBackend ParseSparseBackend(const std::string& name, const std::string& field = "fit.backend");
/// True for the backends that need a symmetric (positive definite) matrix.
inline bool IsCholesky(SparseBackend b) { return b == SparseBackend::kEigenLdlt || b == SparseBackend::kCholmod; }

class SparseSolver {
 public:
  virtual ~SparseSolver() = default;
  virtual bool Analyze(const Eigen::SparseMatrix<double>& A) = 0;
  /// false when A is (numerically) singular or the factorisation fails.
  virtual bool Factorize(const Eigen::SparseMatrix<double>& A) = 0;
  /// x (n×3 for the x, y, z of every node) = A⁻¹ b; false on a failed or non-finite solve.
  virtual bool Solve(const Eigen::MatrixXd& b, Eigen::MatrixXd* x) = 0;
};

/// backend must not be kAuto. Throws std::invalid_argument naming `field` if the backend cannot
/// solve the system (a Cholesky backend with a non-symmetric matrix).
std::unique_ptr<SparseSolver> MakeSparseSolver(SparseBackend backend, bool symmetric,
                                               const std::string& field = "fit.backend");

}  // namespace sb::lattice
