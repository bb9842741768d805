// "exact" Jacobian: J_rg = −H_rr⁻¹ H_rg on the fixed two-ring pattern of ArapHessian,
// r = servoed ∪ free (servoed first, so J_sg is the top 3 n_s rows); and "laplacian".
// The symbolic analysis of H_rr is done once per instance (the pattern depends only on the
// model and the partition); each Compute() refactors numerically (ExactSolver::kDirect) or
// reuses an earlier call's factors with iterative refinement (kRefine) and refactors only when
// that does not converge quickly.
// Factorisation: the ExactFactorization backend (hrr_factorization.h).
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

#include "softbench/common/check.h"
#include "softbench/servo/arap_hessian.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/hrr_factorization.h"

namespace sb::servo {

namespace {

using SolveStats = ExactSolveStats;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Y = A X for a symmetric A stored with both triangles (CSC column j = row j): each output
// row gathers contiguous rows of the row-major X.
RowMajorMatrix SymProduct(const Eigen::SparseMatrix<double>& A, const RowMajorMatrix& X) {
  RowMajorMatrix Y(X.rows(), X.cols());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (int j = 0; j < A.cols(); ++j) {
    auto yj = Y.row(j);
    yj.setZero();
    for (int p = outer[j]; p < outer[j + 1]; ++p) yj.noalias() += val[p] * X.row(inner[p]);
  }
  return Y;
}

class HessianJacobian final : public JacobianProvider {
 public:
  HessianJacobian(const lattice::LatticeModel& model, const NodePartition& p, ExactJacobianOptions o)
      : model_(&model), p_(p), opt_(o), hess_(model), fact_(MakeHrrFactorization(o.factorization)) {
    const int nl = model.NumNodes();
    std::vector<int> rslot(nl, -1), gslot(nl, -1);
    int nr = 0;
    for (int n : p_.servoed) rslot[n] = nr++;
    for (int n : p_.free) rslot[n] = nr++;
    int ng = 0;
    for (int n : p_.AllGripped()) gslot[n] = ng++;
    nr_ = nr;
    ng_ = ng;
    const auto& H = hess_.H();
    std::vector<std::tuple<int, int, int>> rr;  // (col, row, src)
    for (int col = 0; col < H.outerSize(); ++col) {
      const int cn = col / 3, cc = col % 3;
      for (int k = H.outerIndexPtr()[col]; k < H.outerIndexPtr()[col + 1]; ++k) {
        const int row = H.innerIndexPtr()[k];
        const int rn = row / 3, rc = row % 3;
        if (rslot[rn] < 0) continue;
        if (rslot[cn] >= 0) rr.emplace_back(3 * rslot[cn] + cc, 3 * rslot[rn] + rc, k);
        else if (gslot[cn] >= 0) rg_.emplace_back(3 * rslot[rn] + rc, 3 * gslot[cn] + cc, k);
      }
    }
    std::sort(rr.begin(), rr.end());
    const int n = 3 * nr_;
    H_rr_.resize(n, n);
    H_rr_.resizeNonZeros(static_cast<Eigen::Index>(rr.size()));
    std::fill(H_rr_.outerIndexPtr(), H_rr_.outerIndexPtr() + n + 1, 0);
    rr_src_.resize(rr.size());
    for (size_t k = 0; k < rr.size(); ++k) {
      const auto& [c, r, src] = rr[k];
      H_rr_.outerIndexPtr()[c + 1]++;
      H_rr_.innerIndexPtr()[k] = r;
      H_rr_.valuePtr()[k] = 0.0;
      rr_src_[k] = src;
    }
    for (int c = 0; c < n; ++c) H_rr_.outerIndexPtr()[c + 1] += H_rr_.outerIndexPtr()[c];
    // Structural diagonal guarantees a valid symbolic analysis even where values vanish.
    fact_->Analyze(H_rr_);
  }

  std::string Name() const override { return "exact"; }
  const SolveStats& Stats() const { return stats_; }

  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, &R_);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    const int ns = static_cast<int>(p_.servoed.size());
    if (!s.allFinite()) {
      res.status = JacobianStatus::kNonFinite;
    } else {
      if (!hess_.Assemble(s, R_)) {
        res.status = JacobianStatus::kSingular;
      } else {
        FillHrr();
        const Eigen::MatrixXd G = GraspMatrix(p_, s, origins);
        const double* v = hess_.H().valuePtr();
        RowMajorMatrix B;
        if (opt_.compute_jsg) {
          B.setZero(3 * nr_, 3 * ng_);
          for (const auto& [r, c, src] : rg_) B(r, c) = v[src];
        } else {
          // B = H_rg G from the sparse H_rg (only rows next to a gripped node are nonzero):
          // ~10× fewer flops than the dense product, and no dense H_rg to fill.
          const RowMajorMatrix Gr = G;
          B.setZero(3 * nr_, Gr.cols());
          for (const auto& [r, c, src] : rg_) B.row(r).noalias() += v[src] * Gr.row(c);
        }
        res.status = Solve(B);
        if (res.status == JacobianStatus::kOk) {
          if (opt_.compute_jsg) {
            res.J_sg = -X_.topRows(3 * ns);
            res.J_sp = res.J_sg * G;
          } else {
            res.J_sp = -X_.topRows(3 * ns);
          }
        }
      }
    }
    if (res.status != JacobianStatus::kOk) {
      res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * ng_);
      res.J_sp = Eigen::MatrixXd::Zero(3 * ns, 6 * p_.NumGrippers());
    }
    FinishJacobian(&res, t0);
    return res;
  }

 private:
  void FillHrr() {
    const double* v = hess_.H().valuePtr();
    double* dst = H_rr_.valuePtr();
    for (size_t k = 0; k < rr_src_.size(); ++k) dst[k] = v[rr_src_[k]];
  }

  // X_ = H_rr⁻¹ B (see ExactSolver). kOk, or kSingular when the factorisation fails.
  JacobianStatus Solve(const RowMajorMatrix& B) {
    stats_ = SolveStats{};
    const bool warm = opt_.solver == ExactSolver::kRefine && factored_ && X_.rows() == B.rows() &&
                      X_.cols() == B.cols();
    if (warm && skip_ > 0) {
      --skip_;
    } else if (warm) {
      if (Refine(B, opt_.max_refinements)) {
        backoff_ = 0;
        return JacobianStatus::kOk;
      }
      // Stale factors too far off: refactor now, and skip the (wasted) attempt for the next
      // 1, 2, 4, … 16 calls while it keeps failing.
      backoff_ = std::min(16, std::max(1, 2 * backoff_));
      skip_ = backoff_;
    }
    factored_ = false;
    if (!Factor()) return JacobianStatus::kSingular;
    factored_ = true;
    stats_.refactored = true;
    X_ = SolveWithFactors(B);
    return JacobianStatus::kOk;
  }

  // Up to `steps` steps X_ ← X_ + M⁻¹(B − H_rr X_) with the stale factors M, from the previous
  // solution. Converged when a correction is ≤ tolerance·‖X_‖ (the error left is then about
  // ρ·tolerance). Gives up as soon as the observed contraction ρ = ‖ΔX_k‖/‖ΔX_{k−1}‖ says the
  // remaining steps cannot reach the tolerance.
  bool Refine(const RowMajorMatrix& B, int steps) {
    double prev = std::numeric_limits<double>::infinity();
    for (int k = 0; k < steps; ++k) {
      const RowMajorMatrix dX = SolveWithFactors(B - SymProduct(H_rr_, X_));
      X_ += dX;
      ++stats_.refinements;
      const double d = dX.norm(), x = X_.norm();
      stats_.last_correction = x > 0.0 ? d / x : d;
      if (!std::isfinite(d) || !std::isfinite(x)) return false;
      if (d <= opt_.tolerance * x) return true;
      if (k > 0) {
        const double rho = d / prev;
        if (!(rho < 1.0)) return false;
        const double needed = std::log(opt_.tolerance * x / d) / std::log(rho);
        if (k + 1 + needed > steps) return false;
      }
      prev = d;
    }
    return false;
  }

  // The backend of ExactFactorization (its LDLᵀ fall-back where H_rr is not positive definite).
  bool Factor() {
    const bool ok = fact_->Factor(H_rr_);
    stats_.factorization = fact_->LastFactorization();
    return ok;
  }

  RowMajorMatrix SolveWithFactors(const RowMajorMatrix& B) const { return fact_->Solve(B); }

  const lattice::LatticeModel* model_;
  NodePartition p_;
  ExactJacobianOptions opt_;
  ArapHessian hess_;
  int nr_ = 0, ng_ = 0;
  Eigen::SparseMatrix<double> H_rr_;
  std::vector<int> rr_src_;
  std::vector<std::tuple<int, int, int>> rg_;  // (row in r, col in g, src)
  std::unique_ptr<HrrFactorization> fact_;
  bool factored_ = false;  // fact_ holds valid factors of some earlier H_rr
  int backoff_ = 0, skip_ = 0;  // kRefine: calls to refactor without trying the stale factors
  RowMajorMatrix X_;       // last solution H_rr⁻¹ B (warm start for kRefine)
  SolveStats stats_;
  lattice::Rotations R_;
};

// Rotations frozen: H = L ⊗ I is constant and coordinate-separable, so the scalar
// J = −L_rr⁻¹ L_rg (n_r × n_g) is computed once and J_sg = J_s ⊗ I₃.
class LaplacianJacobian final : public JacobianProvider {
 public:
  LaplacianJacobian(const lattice::LatticeModel& model, const NodePartition& p) : model_(&model), p_(p) {
    const int nl = model.NumNodes();
    std::vector<int> rslot(nl, -1), gslot(nl, -1);
    int nr = 0, ng = 0;
    for (int n : p_.servoed) rslot[n] = nr++;
    for (int n : p_.free) rslot[n] = nr++;
    for (int n : p_.AllGripped()) gslot[n] = ng++;
    std::vector<Eigen::Triplet<double>> trr;
    Eigen::MatrixXd L_rg = Eigen::MatrixXd::Zero(nr, ng);
    const Eigen::SparseMatrix<double>& L = model.Laplacian();
    for (int c = 0; c < L.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(L, c); it; ++it) {
        const int r = rslot[it.row()];
        if (r < 0) continue;
        if (rslot[c] >= 0) trr.emplace_back(r, rslot[c], it.value());
        else L_rg(r, gslot[c]) = it.value();
      }
    Eigen::SparseMatrix<double> L_rr(nr, nr);
    L_rr.setFromTriplets(trr.begin(), trr.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L_rr);
    const int ns = static_cast<int>(p_.servoed.size());
    J_sg_ = Eigen::MatrixXd::Zero(3 * ns, 3 * ng);
    ok_ = ldlt.info() == Eigen::Success;
    if (ok_) {
      const Eigen::MatrixXd X = -ldlt.solve(L_rg);
      for (int a = 0; a < ns; ++a)
        for (int b = 0; b < ng; ++b) J_sg_.block<3, 3>(3 * a, 3 * b) = X(a, b) * Mat3::Identity();
      ok_ = J_sg_.allFinite();
    }
  }
  std::string Name() const override { return "laplacian"; }
  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, nullptr);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    res.J_sg = J_sg_;
    if (!s.allFinite()) res.status = JacobianStatus::kNonFinite;
    else if (!ok_) res.status = JacobianStatus::kSingular;
    res.J_sp = res.status == JacobianStatus::kOk ? Eigen::MatrixXd(J_sg_ * GraspMatrix(p_, s, origins))
                                                 : Eigen::MatrixXd::Zero(J_sg_.rows(), 6 * p_.NumGrippers());
    if (res.status != JacobianStatus::kOk) res.J_sg.setZero();
    FinishJacobian(&res, t0);
    return res;
  }

 private:
  const lattice::LatticeModel* model_;
  NodePartition p_;
  Eigen::MatrixXd J_sg_;
  bool ok_ = false;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakeExactJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                    const ExactJacobianOptions& o) {
  o.Validate();
  return std::make_unique<HessianJacobian>(model, p, o);
}

bool GetExactSolveStats(const JacobianProvider& J, ExactSolveStats* out) {
  const auto* h = dynamic_cast<const HessianJacobian*>(&J);
  if (h == nullptr) return false;
  if (out != nullptr) *out = h->Stats();
  return true;
}

std::unique_ptr<JacobianProvider> MakeLaplacianJacobian(const lattice::LatticeModel& model, const NodePartition& p) {
  return std::make_unique<LaplacianJacobian>(model, p);
}

}  // namespace sb::servo
