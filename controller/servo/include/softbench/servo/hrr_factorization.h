#pragma once
/// The factorisation of H_rr behind the "exact" Jacobian (jacobian.h): one interface over the
/// selectable Cholesky backends, so that they can be compared on the same matrices.
///
/// Every backend analyses the pattern once (Analyze), refactors numerically per call (Factor)
/// and solves all right-hand sides at once (Solve). H_rr is symmetric with both triangles
/// stored, n divisible by 3 (node blocks). Where H_rr is not positive definite (tracked shapes
/// away from equilibrium can make it indefinite) the LLᵀ backends fall back, for that call, to
/// Eigen's SimplicialLDLT on the node-graph AMD ordering, which takes negative pivots.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace sb::servo {

/// How H_rr is factored (controller/servo/README.md has the measurement behind the default):
///   kSupernodal        hand-written supernodal LLᵀ with AVX2+FMA dense kernels (supernodal_cholesky.h);
///                      on a CPU without them, Eigen SimplicialLDLT (as kSimplicial)
///   kSimplicial        Eigen SimplicialLDLT, node-graph AMD (BlockAmdOrdering<3>)
///   kSimplicialLlt     Eigen SimplicialLLT, node-graph AMD
///   kCholmodSupernodal CHOLMOD supernodal LLᵀ (Eigen::CholmodSupernodalLLT, CHOLMOD's ordering)
///   kDenseLlt          Eigen dense LLT of H_rr as a full matrix
enum class ExactFactorization { kSupernodal, kSimplicial, kSimplicialLlt, kCholmodSupernodal, kDenseLlt };
/// "supernodal" | "simplicial" | "simplicial_llt" | "cholmod_supernodal" | "dense_llt".
const char* ToString(ExactFactorization f);
/// Inverse of ToString; throws std::invalid_argument naming `field`, the value and the choices.
ExactFactorization ExactFactorizationFromString(const std::string& s,
                                                const std::string& field = "jacobian.exact.factorization");
/// Throws std::invalid_argument naming `field` if f is not one of the enumerators.
void ValidateExactFactorization(ExactFactorization f, const std::string& field);

class HrrFactorization {
 public:
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  virtual ~HrrFactorization() = default;
  /// Symbolic analysis of A's pattern (the values are not read).
  virtual void Analyze(const Eigen::SparseMatrix<double>& A) = 0;
  /// Numeric factorisation of A (the analysed pattern). false if A is singular or not finite.
  virtual bool Factor(const Eigen::SparseMatrix<double>& A) = 0;
  /// X = A⁻¹ B. Precondition: the last Factor() returned true.
  virtual RowMajorMatrix Solve(const RowMajorMatrix& B) const = 0;
  /// What the last successful Factor() ran, e.g. "supernodal_llt" or "simplicial_ldlt".
  virtual const char* LastFactorization() const = 0;
};

std::unique_ptr<HrrFactorization> MakeHrrFactorization(ExactFactorization f);

}  // namespace sb::servo
