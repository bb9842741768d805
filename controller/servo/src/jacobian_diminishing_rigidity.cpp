// "diminishing-rigidity" Jacobian (Berenson, "Manipulation of deformable objects without
// modeling and simulating deformation", IROS 2013): node i follows gripper l with weights
// that decay with the geodesic distance d(i, l) on the rest lattice graph:
//     J_sp block (i, l) = [ e^{−k_t d} I ,  −e^{−k_r d} [s_i − o_l]× ]
// (the rotation part is "ω × r" of a point rigidly attached to the gripper).
// d(i, l) = shortest-path length over lattice edges (rest lengths) from i to the nearest node
// gripped by l. This variant defines J_sp directly; its J_sg is the translational analogue
// per gripped node, e^{−k_t d(i,l)} I / |G_l|, so J_sg·G reproduces the translation columns
// of J_sp but not (for k_r != k_t or a gripper offset) the rotation columns.
#include <chrono>
#include <limits>
#include <queue>

#include "softbench/common/check.h"
#include "softbench/servo/jacobian.h"

namespace sb::servo {

namespace {

class DiminishingRigidityJacobian final : public JacobianProvider {
 public:
  DiminishingRigidityJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                              DiminishingRigidityOptions o)
      : model_(&model), p_(p), opt_(o) {
    const int nl = model.NumNodes();
    const auto& off = model.NeighbourOffsets();
    const auto& idx = model.NeighbourIndices();
    const Points& su = model.RestNodes();
    dist_.resize(p.NumGrippers());
    for (int l = 0; l < p.NumGrippers(); ++l) {
      std::vector<double> d(nl, std::numeric_limits<double>::infinity());
      using Item = std::pair<double, int>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
      for (int n : p.gripped[l]) {
        d[n] = 0.0;
        pq.emplace(0.0, n);
      }
      while (!pq.empty()) {
        const auto [dn, n] = pq.top();
        pq.pop();
        if (dn > d[n]) continue;
        for (int e = off[n]; e < off[n + 1]; ++e) {
          const int j = idx[e];
          const double nd = dn + (su.col(n) - su.col(j)).norm();
          if (nd < d[j]) {
            d[j] = nd;
            pq.emplace(nd, j);
          }
        }
      }
      dist_[l] = std::move(d);
    }
  }
  std::string Name() const override { return "diminishing-rigidity"; }

  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, nullptr);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    const int ns = static_cast<int>(p_.servoed.size());
    const int m = p_.NumGrippers();
    res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * p_.NumGripped());
    res.J_sp = Eigen::MatrixXd::Zero(3 * ns, 6 * m);
    for (int a = 0; a < ns; ++a) {
      const int i = p_.servoed[a];
      int col = 0;
      for (int l = 0; l < m; ++l) {
        const double d = dist_[l][i];
        // Disconnected from the gripper (pruned lattices): no influence.
        const double et = std::isfinite(d) ? std::exp(-opt_.k_translation * d) : 0.0;
        const double er = std::isfinite(d) ? std::exp(-opt_.k_rotation * d) : 0.0;
        res.J_sp.block<3, 3>(3 * a, 6 * l) = et * Mat3::Identity();
        res.J_sp.block<3, 3>(3 * a, 6 * l + 3) = -er * Skew(s.col(i) - origins[l]);
        const double share = et / static_cast<double>(p_.gripped[l].size());
        for (size_t k = 0; k < p_.gripped[l].size(); ++k, col += 3)
          res.J_sg.block<3, 3>(3 * a, col) = share * Mat3::Identity();
      }
    }
    FinishJacobian(&res, t0);
    return res;
  }

 private:
  const lattice::LatticeModel* model_;
  NodePartition p_;
  DiminishingRigidityOptions opt_;
  std::vector<std::vector<double>> dist_;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakeDiminishingRigidityJacobian(const lattice::LatticeModel& model,
                                                                  const NodePartition& p,
                                                                  const DiminishingRigidityOptions& o) {
  o.Validate();
  return std::make_unique<DiminishingRigidityJacobian>(model, p, o);
}

}  // namespace sb::servo
