// "paper" Jacobian: eq. (9)–(24) of Shetab-Bushehri et al. (T-RO 2023) LITERALLY as printed.
// Kept literal on purpose — it is the published method users compare against — including
// where it departs from the derivative of the ARAP gradient:
//  * A_i (eq. 13) is built from ABSOLUTE coordinates of s^c, so the result changes when the
//    scene is translated (see the translation-invariance test);
//  * q_i, q_j (eq. 16–17) sum the three components of h × u into one scalar row, which eq. (19)
//    copies into three identical rows of Q;
//  * J_sg is eq. (24): Schur complement on the free block (factorisations, no explicit inverses).
// The same construction under other readings of those two points (PaperReading) gives the
// "paper-centred" variant (jacobian_paper_centred.cpp) and the readings of docs/paper-jacobian.md.
#include <Eigen/LU>
#include <Eigen/SparseLU>
#include <chrono>
#include <cmath>

#include "softbench/common/check.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/jacobian_paper.h"

namespace sb::servo {

const char* ToString(PaperCoordinates c) {
  switch (c) {
    case PaperCoordinates::kAbsolute: return "absolute";
    case PaperCoordinates::kNodeRelative: return "node";
    case PaperCoordinates::kCentroidRelative: return "centroid";
  }
  return "unknown";
}
const char* ToString(PaperRows r) { return r == PaperRows::kSummed ? "summed" : "full"; }

bool PaperHessian(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R,
                  Eigen::SparseMatrix<double>* H, const PaperReading& reading) {
  const int nl = model.NumNodes();
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  // M_i = (A_iᵀ A_i)⁻¹ A_iᵀ, 3 × 3 d_i, on the one-ring K_i = {i} ∪ N_i (eq. 12–14).
  std::vector<Eigen::MatrixXd> M(nl);
  std::vector<std::vector<int>> K(nl);
  bool ok = true;
  for (int i = 0; i < nl; ++i) {
    K[i].push_back(i);
    for (int e = off[i]; e < off[i + 1]; ++e) K[i].push_back(idx[e]);
    const int d = static_cast<int>(K[i].size());
    Vec3 origin = Vec3::Zero();  // kAbsolute: the caller's frame
    if (reading.coordinates == PaperCoordinates::kNodeRelative) origin = s.col(i);
    if (reading.coordinates == PaperCoordinates::kCentroidRelative) {
      for (int k = 0; k < d; ++k) origin += s.col(K[i][k]);
      origin /= d;
    }
    Eigen::MatrixXd A(3 * d, 3);
    for (int k = 0; k < d; ++k) {
      const Vec3 p = s.col(K[i][k]) - origin;
      A.block<3, 3>(3 * k, 0) << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;
    }
    const Mat3 AtA = A.transpose() * A;
    const Eigen::PartialPivLU<Mat3> lu(AtA);
    // Relative singularity test: a one-ring collapsed onto a line through the origin (or to a
    // point) makes A_iᵀA_i rank deficient.
    const double n3 = std::pow(AtA.norm(), 3);
    if (!(std::abs(AtA.determinant()) > 1e-12 * n3)) ok = false;
    M[i] = lu.solve(A.transpose());
    // Node-relative w: h_i = M_i (w_i − 1 ⊗ s_i), so node i's columns (k = 0) carry −Σ_k M_i,k
    // (its own block of A is zero). Centroid-relative needs nothing: Σ_k A_k = 0 there.
    if (reading.coordinates == PaperCoordinates::kNodeRelative) {
      Mat3 sum = Mat3::Zero();
      for (int k = 0; k < d; ++k) sum += M[i].middleCols<3>(3 * k);
      M[i].middleCols<3>(0) -= sum;
    }
  }
  std::vector<Eigen::Triplet<double>> trip;
  const Eigen::SparseMatrix<double>& L = model.Laplacian();
  for (int c = 0; c < L.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, c); it; ++it)
      for (int a = 0; a < 3; ++a) trip.emplace_back(3 * it.row() + a, 3 * it.col() + a, it.value());
  // q of eq. (16)/(17) for node n with vector u: (w/2)(u1 (M3 − M2) + u2 (M1 − M3) + u3 (M2 − M1)).
  auto q_of = [&](int n, const Vec3& u, double wij) -> Eigen::RowVectorXd {
    const Eigen::MatrixXd& Mn = M[n];
    return (0.5 * wij) * (u[0] * (Mn.row(2) - Mn.row(1)) + u[1] * (Mn.row(0) - Mn.row(2)) +
                          u[2] * (Mn.row(1) - Mn.row(0)));
  };
  // Full rows: (w/2)·(−[u]×)·M_n, the derivative of each component of h_n × u (its three rows
  // summed are q_of's row).
  auto q_block = [&](int n, const Vec3& u, double wij) -> Eigen::MatrixXd {
    Mat3 minus_ux;
    minus_ux << 0, u.z(), -u.y(), -u.z(), 0, u.x(), u.y(), -u.x(), 0;
    return (0.5 * wij) * minus_ux * M[n];
  };
  for (int i = 0; i < nl; ++i) {
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      const Vec3 eu = su.col(i) - su.col(j);
      if (reading.rows == PaperRows::kFull) {
        const Eigen::MatrixXd Qi = q_block(i, R[i] * eu, w[e]), Qj = q_block(j, R[j] * eu, w[e]);
        for (int r = 0; r < 3; ++r) {
          for (size_t k = 0; k < K[i].size(); ++k)
            for (int c = 0; c < 3; ++c) trip.emplace_back(3 * i + r, 3 * K[i][k] + c, -Qi(r, 3 * k + c));
          for (size_t k = 0; k < K[j].size(); ++k)
            for (int c = 0; c < 3; ++c) trip.emplace_back(3 * i + r, 3 * K[j][k] + c, -Qj(r, 3 * k + c));
        }
        continue;
      }
      const Eigen::RowVectorXd qi = q_of(i, R[i] * eu, w[e]);
      const Eigen::RowVectorXd qj = q_of(j, R[j] * eu, w[e]);
      // eq. (20)–(21): add q into the three (identical) rows of node i; H = L' − Q.
      for (int r = 0; r < 3; ++r) {
        for (size_t k = 0; k < K[i].size(); ++k)
          for (int c = 0; c < 3; ++c) trip.emplace_back(3 * i + r, 3 * K[i][k] + c, -qi[3 * k + c]);
        for (size_t k = 0; k < K[j].size(); ++k)
          for (int c = 0; c < 3; ++c) trip.emplace_back(3 * i + r, 3 * K[j][k] + c, -qj[3 * k + c]);
      }
    }
  }
  H->resize(3 * nl, 3 * nl);
  H->setFromTriplets(trip.begin(), trip.end());
  return ok;
}

namespace {

// Rows/cols of H for the node list (3 per node), as a sparse selection matrix product.
Eigen::SparseMatrix<double> Selector(const std::vector<int>& nodes, int nl) {
  Eigen::SparseMatrix<double> S(3 * static_cast<int>(nodes.size()), 3 * nl);
  std::vector<Eigen::Triplet<double>> t;
  for (size_t a = 0; a < nodes.size(); ++a)
    for (int c = 0; c < 3; ++c) t.emplace_back(3 * static_cast<int>(a) + c, 3 * nodes[a] + c, 1.0);
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

class PaperJacobian final : public JacobianProvider {
 public:
  PaperJacobian(const lattice::LatticeModel& model, const NodePartition& p, const PaperReading& reading,
                std::string name)
      : model_(&model), p_(p), reading_(reading), name_(std::move(name)) {
    const int nl = model.NumNodes();
    Ss_ = Selector(p_.servoed, nl);
    Sf_ = Selector(p_.free, nl);
    Sg_ = Selector(p_.AllGripped(), nl);
  }
  std::string Name() const override { return name_; }

  JacobianResult Compute(const JacobianInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    JacobianResult res;
    const Points& s = CheckInput(in, *model_, p_, &R_);
    const std::vector<Vec3> origins = GripperOrigins(in, p_);
    const int ns = static_cast<int>(p_.servoed.size());
    const int ng = p_.NumGripped();
    res.J_sg = Eigen::MatrixXd::Zero(3 * ns, 3 * ng);
    if (!s.allFinite()) {
      res.status = JacobianStatus::kNonFinite;
    } else if (Eigen::SparseMatrix<double> H; !PaperHessian(*model_, s, R_, &H, reading_)) {
      res.status = JacobianStatus::kSingular;
    } else {
      const Eigen::SparseMatrix<double> Hss = Ss_ * H * Ss_.transpose();
      const Eigen::MatrixXd Hsg = Eigen::MatrixXd(Ss_ * H * Sg_.transpose());
      if (p_.free.empty()) {
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(Hss);
        if (lu.info() != Eigen::Success) res.status = JacobianStatus::kSingular;
        else res.J_sg = -lu.solve(Hsg);
      } else {
        const Eigen::SparseMatrix<double> Hff = Sf_ * H * Sf_.transpose();
        const Eigen::SparseMatrix<double> Hsf = Ss_ * H * Sf_.transpose();
        const Eigen::MatrixXd Hfs = Eigen::MatrixXd(Sf_ * H * Ss_.transpose());
        const Eigen::MatrixXd Hfg = Eigen::MatrixXd(Sf_ * H * Sg_.transpose());
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(Hff);
        if (lu.info() != Eigen::Success) {
          res.status = JacobianStatus::kSingular;
        } else {
          // eq. (24): J_sg = −(H_ss − H_sf H_ff⁻¹ H_fs)⁻¹ (H_sg − H_sf H_ff⁻¹ H_fg)
          const Eigen::MatrixXd Yfs = lu.solve(Hfs), Yfg = lu.solve(Hfg);
          const Eigen::MatrixXd S = Eigen::MatrixXd(Hss) - Hsf * Yfs;
          const Eigen::MatrixXd T = Hsg - Hsf * Yfg;
          const Eigen::FullPivLU<Eigen::MatrixXd> slu(S);
          if (!slu.isInvertible()) res.status = JacobianStatus::kSingular;
          else res.J_sg = -slu.solve(T);
        }
      }
    }
    res.J_sp = res.J_sg * GraspMatrix(p_, s.allFinite() ? s : model_->RestNodes(), origins);
    if (res.status != JacobianStatus::kOk) {
      res.J_sg.setZero();
      res.J_sp.setZero();
    }
    FinishJacobian(&res, t0);
    return res;
  }

 private:
  const lattice::LatticeModel* model_;
  NodePartition p_;
  PaperReading reading_;
  std::string name_;
  Eigen::SparseMatrix<double> Ss_, Sf_, Sg_;
  lattice::Rotations R_;
};

}  // namespace

std::unique_ptr<JacobianProvider> MakePaperJacobian(const lattice::LatticeModel& model, const NodePartition& p) {
  return std::make_unique<PaperJacobian>(model, p, PaperReading{}, "paper");
}

std::unique_ptr<JacobianProvider> MakePaperReadingJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                           const PaperReading& reading, std::string name) {
  return std::make_unique<PaperJacobian>(model, p, reading, std::move(name));
}

}  // namespace sb::servo
