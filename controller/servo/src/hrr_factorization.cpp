// The Cholesky backends of the exact Jacobian's H_rr (hrr_factorization.h). The only
// translation unit of the servo library that includes SuiteSparse (CHOLMOD).
#include "softbench/servo/hrr_factorization.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "softbench/common/check.h"
#include "softbench/servo/supernodal_cholesky.h"

namespace sb::servo {

namespace {

using RowMajorMatrix = HrrFactorization::RowMajorMatrix;
using Sparse = Eigen::SparseMatrix<double>;

// X = A⁻¹ B with the LDLᵀ factors of `ldlt`, all right-hand sides at once. Eigen's
// SimplicialLDLT::solve walks the sparse factor once per RHS column; here each factor entry
// updates a contiguous row of all k RHS (row-major), which is several times faster for the
// 12–96 RHS of a Jacobian.
template <typename Ldlt>
RowMajorMatrix SolveMany(const Ldlt& ldlt, const RowMajorMatrix& B) {
  RowMajorMatrix Y = ldlt.permutationP() * B;
  const Sparse& L = ldlt.matrixL().nestedExpression();
  const int n = static_cast<int>(L.cols());
  const int* outer = L.outerIndexPtr();
  const int* inner = L.innerIndexPtr();
  const double* val = L.valuePtr();
  for (int j = 0; j < n; ++j) {  // L y = b, unit lower (CSC: column j scatters into rows i > j)
    const auto yj = Y.row(j);
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (inner[p] > j) Y.row(inner[p]).noalias() -= val[p] * yj;
  }
  const Eigen::VectorXd& D = ldlt.vectorD();
  for (int j = 0; j < n; ++j) Y.row(j) /= D(j);
  for (int j = n - 1; j >= 0; --j) {  // Lᵀ x = y: row j of Lᵀ is column j of L
    auto yj = Y.row(j);
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (inner[p] > j) yj.noalias() -= val[p] * Y.row(inner[p]);
  }
  return ldlt.permutationPinv() * Y;
}

// Eigen SimplicialLDLT on the node-graph AMD ordering: a backend of its own and the fall-back
// of the LLᵀ backends where H_rr is not positive definite (analysed on first use).
class Ldlt {
 public:
  bool Factor(const Sparse& A) {
    if (!analyzed_) {
      s_.analyzePattern(A);
      analyzed_ = true;
    }
    s_.factorize(A);
    if (s_.info() != Eigen::Success) return false;
    const auto& D = s_.vectorD();
    if (!D.allFinite()) return false;
    const double dmax = D.cwiseAbs().maxCoeff();
    return dmax > 0.0 && (D.array().abs() > 1e-12 * dmax).all();
  }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const { return SolveMany(s_, B); }

 private:
  Eigen::SimplicialLDLT<Sparse, Eigen::Lower, BlockAmdOrdering<3>> s_;
  bool analyzed_ = false;
};

class SimplicialLdlt final : public HrrFactorization {
 public:
  void Analyze(const Sparse&) override {}
  bool Factor(const Sparse& A) override { return ldlt_.Factor(A); }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const override { return ldlt_.Solve(B); }
  const char* LastFactorization() const override { return "simplicial_ldlt"; }

 private:
  Ldlt ldlt_;
};

// An LLᵀ backend `Llt` (Analyze / Factor / Solve / name) with the LDLᵀ fall-back.
template <class Llt>
class WithFallback final : public HrrFactorization {
 public:
  void Analyze(const Sparse& A) override { llt_.Analyze(A); }
  bool Factor(const Sparse& A) override {
    use_ldlt_ = !llt_.Factor(A);
    return !use_ldlt_ || ldlt_.Factor(A);
  }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const override {
    return use_ldlt_ ? ldlt_.Solve(B) : llt_.Solve(B);
  }
  const char* LastFactorization() const override { return use_ldlt_ ? "simplicial_ldlt" : Llt::kName; }

 private:
  Llt llt_;
  Ldlt ldlt_;
  bool use_ldlt_ = false;
};

struct Supernodal {
  static constexpr const char* kName = "supernodal_llt";
  void Analyze(const Sparse& A) { c.Analyze(A); }
  bool Factor(const Sparse& A) { return c.Factor(A); }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const { return c.Solve(B); }
  SupernodalCholesky c;
};

struct SimplicialLlt {
  static constexpr const char* kName = "simplicial_llt";
  void Analyze(const Sparse& A) { s.analyzePattern(A); }
  bool Factor(const Sparse& A) {
    s.factorize(A);
    return s.info() == Eigen::Success && s.matrixL().nestedExpression().coeffs().allFinite();
  }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const { return s.solve(Eigen::MatrixXd(B)); }
  Eigen::SimplicialLLT<Sparse, Eigen::Lower, BlockAmdOrdering<3>> s;
};

struct CholmodSupernodal {
  static constexpr const char* kName = "cholmod_supernodal_llt";
  CholmodSupernodal() { s.cholmod().print = 0; }  // "not positive definite" is a status here
  void Analyze(const Sparse& A) { s.analyzePattern(A); }
  bool Factor(const Sparse& A) {
    if (!A.coeffs().allFinite()) return false;
    s.factorize(A);
    return s.info() == Eigen::Success;
  }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const { return s.solve(Eigen::MatrixXd(B)); }
  Eigen::CholmodSupernodalLLT<Sparse, Eigen::Lower> s;
};

struct DenseLlt {
  static constexpr const char* kName = "dense_llt";
  void Analyze(const Sparse&) {}
  bool Factor(const Sparse& A) {
    if (!A.coeffs().allFinite()) return false;
    s.compute(Eigen::MatrixXd(A));
    return s.info() == Eigen::Success;
  }
  RowMajorMatrix Solve(const RowMajorMatrix& B) const { return s.solve(Eigen::MatrixXd(B)); }
  Eigen::LLT<Eigen::MatrixXd> s;
};

}  // namespace

const char* ToString(ExactFactorization f) {
  switch (f) {
    case ExactFactorization::kSupernodal: return "supernodal";
    case ExactFactorization::kSimplicial: return "simplicial";
    case ExactFactorization::kSimplicialLlt: return "simplicial_llt";
    case ExactFactorization::kCholmodSupernodal: return "cholmod_supernodal";
    case ExactFactorization::kDenseLlt: return "dense_llt";
  }
  return "?";
}

namespace {
constexpr const char* kChoices = "must be one of supernodal, simplicial, simplicial_llt, cholmod_supernodal, dense_llt";
}

ExactFactorization ExactFactorizationFromString(const std::string& s, const std::string& field) {
  for (ExactFactorization f : {ExactFactorization::kSupernodal, ExactFactorization::kSimplicial,
                               ExactFactorization::kSimplicialLlt, ExactFactorization::kCholmodSupernodal,
                               ExactFactorization::kDenseLlt})
    if (s == ToString(f)) return f;
  InvalidArgument(field, s, kChoices);
}

void ValidateExactFactorization(ExactFactorization f, const std::string& field) {
  if (std::string(ToString(f)) == "?") InvalidArgument(field, static_cast<int>(f), kChoices);
}

std::unique_ptr<HrrFactorization> MakeHrrFactorization(ExactFactorization f) {
  ValidateExactFactorization(f, "jacobian.exact.factorization");
  switch (f) {
    case ExactFactorization::kSupernodal:
      if (!SupernodalCholesky::Available()) return std::make_unique<SimplicialLdlt>();
      return std::make_unique<WithFallback<Supernodal>>();
    case ExactFactorization::kSimplicial: return std::make_unique<SimplicialLdlt>();
    case ExactFactorization::kSimplicialLlt: return std::make_unique<WithFallback<SimplicialLlt>>();
    case ExactFactorization::kCholmodSupernodal: return std::make_unique<WithFallback<CholmodSupernodal>>();
    case ExactFactorization::kDenseLlt: return std::make_unique<WithFallback<DenseLlt>>();
  }
  return nullptr;
}

}  // namespace sb::servo
