// "exact" and "laplacian" Jacobians: J_rg = −H_rr⁻¹ H_rg on the fixed two-ring pattern of
// ArapHessian, r = servoed ∪ free (servoed first, so J_sg is the top 3 n_s rows).
// The symbolic analysis of H_rr is done once per instance (the pattern depends only on the
// model and the partition); each Compute() only refactors numerically.
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <tuple>

#include "softbench/common/check.h"
#include "softbench/servo/arap_hessian.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"

namespace sb::servo {

namespace {

class HessianJacobian final : public JacobianProvider {
 public:
  HessianJacobian(const lattice::LatticeModel& model, const NodePartition& p, bool frozen, ExactJacobianOptions o)
      : model_(&model), p_(p), frozen_(frozen), opt_(o), hess_(model) {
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
    ldlt_.analyzePattern(H_rr_);
    if (frozen_) {
      hess_.AssembleLaplacian();
      frozen_ok_ = Factor();
    }
  }

  std::string Name() const override { return frozen_ ? "laplacian" : "exact"; }

  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, frozen_ ? nullptr : &R_);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    const int ns = static_cast<int>(p_.servoed.size());
    if (!s.allFinite()) {
      res.status = JacobianStatus::kNonFinite;
    } else {
      bool ok = frozen_ ? frozen_ok_ : (hess_.Assemble(s, R_) && Factor());
      if (!ok) {
        res.status = JacobianStatus::kSingular;
      } else {
        const Eigen::MatrixXd G = GraspMatrix(p_, s, origins);
        Eigen::MatrixXd H_rg = Eigen::MatrixXd::Zero(3 * nr_, 3 * ng_);
        const double* v = hess_.H().valuePtr();
        for (const auto& [r, c, src] : rg_) H_rg(r, c) = v[src];
        if (opt_.compute_jsg || frozen_) {
          const Eigen::MatrixXd X = ldlt_.solve(H_rg);
          res.J_sg = -X.topRows(3 * ns);
          res.J_sp = res.J_sg * G;
        } else {
          const Eigen::MatrixXd X = ldlt_.solve(H_rg * G);
          res.J_sp = -X.topRows(3 * ns);
        }
      }
    }
    if (res.status != JacobianStatus::kOk) {
      res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * ng_);
      res.J_sp = Eigen::MatrixXd::Zero(3 * ns, 6 * p_.NumGrippers());
    }
    FinishJacobian(&res);
    res.cost_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  bool Factor() {
    const double* v = hess_.H().valuePtr();
    double* dst = H_rr_.valuePtr();
    for (size_t k = 0; k < rr_src_.size(); ++k) dst[k] = v[rr_src_[k]];
    ldlt_.factorize(H_rr_);
    if (ldlt_.info() != Eigen::Success) return false;
    const auto& D = ldlt_.vectorD();
    if (!D.allFinite()) return false;
    const double dmax = D.cwiseAbs().maxCoeff();
    return dmax > 0.0 && (D.array().abs() > 1e-12 * dmax).all();
  }

  const lattice::LatticeModel* model_;
  NodePartition p_;
  bool frozen_;
  ExactJacobianOptions opt_;
  ArapHessian hess_;
  int nr_ = 0, ng_ = 0;
  Eigen::SparseMatrix<double> H_rr_;
  std::vector<int> rr_src_;
  std::vector<std::tuple<int, int, int>> rg_;  // (row in r, col in g, src)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  lattice::Rotations R_;
  bool frozen_ok_ = false;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakeExactJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                    const ExactJacobianOptions& o) {
  o.Validate();
  return std::make_unique<HessianJacobian>(model, p, false, o);
}

std::unique_ptr<JacobianProvider> MakeLaplacianJacobian(const lattice::LatticeModel& model, const NodePartition& p) {
  return std::make_unique<HessianJacobian>(model, p, true, ExactJacobianOptions{});
}

}  // namespace sb::servo
