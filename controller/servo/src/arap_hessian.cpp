#include "softbench/servo/arap_hessian.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "softbench/common/check.h"

namespace sb::servo {

namespace {

// K_i = (tr(P_i) I − P_i)⁻¹ with P_i = R_iᵀ F_i (symmetrised: it is symmetric at the exact
// polar factor; rounding makes it slightly not).
bool RotationStiffness(const lattice::LatticeModel& model, const Points& s, const Mat3& Ri, int i, Mat3* K) {
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  Mat3 F = Mat3::Zero();
  for (int e = off[i]; e < off[i + 1]; ++e) {
    const int j = idx[e];
    F.noalias() += w[e] * (s.col(i) - s.col(j)) * (su.col(i) - su.col(j)).transpose();
  }
  Mat3 P = Ri.transpose() * F;
  P = 0.5 * (P + P.transpose());
  const Mat3 A = P.trace() * Mat3::Identity() - P;
  const double scale = std::max(A.cwiseAbs().maxCoeff(), 1e-300);
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-12 * scale * scale * scale)) return false;
  *K = A.inverse();
  return K->allFinite();
}

}  // namespace

bool RotationVelocity(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R,
                      const Points& ds, Points* omega) {
  const int nl = model.NumNodes();
  SB_CHECK(s.cols() == nl && ds.cols() == nl && static_cast<int>(R.size()) == nl && omega != nullptr);
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  omega->setZero(3, nl);
  bool ok = true;
  for (int i = 0; i < nl; ++i) {
    Mat3 K;
    if (!RotationStiffness(model, s, R[i], i, &K)) {
      ok = false;
      continue;
    }
    Vec3 Bds = Vec3::Zero();
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      Bds += w[e] * Skew(su.col(i) - su.col(j)) * (R[i].transpose() * (ds.col(i) - ds.col(j)));
    }
    omega->col(i) = K * Bds;
  }
  return ok;
}

Points ArapGradient(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R) {
  Points b;
  lattice::ArapRhs(model, R, &b);
  const Eigen::MatrixXd Ls = model.Laplacian() * s.transpose();  // nl×3
  return Ls.transpose() - b;
}

ArapHessian::ArapHessian(const lattice::LatticeModel& model) : model_(&model) {
  const int nl = model.NumNodes();
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  auto ring1 = [&](int i) {
    std::vector<int> r{i};
    r.insert(r.end(), idx.begin() + off[i], idx.begin() + off[i + 1]);
    return r;
  };
  // Two-ring of each node (sorted): the union of the one-rings of its one-ring.
  std::vector<std::vector<int>> ring2(nl);
  for (int m = 0; m < nl; ++m) {
    std::vector<int> r;
    for (int k : ring1(m)) {
      auto rk = ring1(k);
      r.insert(r.end(), rk.begin(), rk.end());
    }
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    ring2[m] = std::move(r);
  }
  col_len_.resize(nl);
  std::vector<int> col_start(nl + 1, 0);
  for (int m = 0; m < nl; ++m) {
    col_len_[m] = 3 * static_cast<int>(ring2[m].size());
    col_start[m + 1] = col_start[m] + 3 * col_len_[m];
  }
  const int n = 3 * nl;
  const int nnz = col_start[nl];
  H_.resize(n, n);
  H_.resizeNonZeros(nnz);
  int* outer = H_.outerIndexPtr();
  int* inner = H_.innerIndexPtr();
  for (int m = 0; m < nl; ++m) {
    for (int c = 0; c < 3; ++c) {
      const int start = col_start[m] + c * col_len_[m];
      outer[3 * m + c] = start;
      for (size_t a = 0; a < ring2[m].size(); ++a)
        for (int r = 0; r < 3; ++r) inner[start + 3 * static_cast<int>(a) + r] = 3 * ring2[m][a] + r;
    }
  }
  outer[n] = nnz;
  std::fill(H_.valuePtr(), H_.valuePtr() + nnz, 0.0);
  auto pos = [&](int k, int m) {  // value index of block (k, m) entry (0, 0)
    const auto it = std::lower_bound(ring2[m].begin(), ring2[m].end(), k);
    SB_CHECK(it != ring2[m].end() && *it == k);
    return col_start[m] + 3 * static_cast<int>(it - ring2[m].begin());
  };
  ring_off_.assign(nl + 1, 0);
  for (int i = 0; i < nl; ++i) {
    const auto r = ring1(i);
    const int d = static_cast<int>(r.size());
    ring_off_[i + 1] = ring_off_[i] + d * d;
    for (int a = 0; a < d; ++a)
      for (int b = 0; b < d; ++b) block_pos_.push_back(pos(r[a], r[b]));
  }
  diag_pos_.resize(nl);
  for (int m = 0; m < nl; ++m) diag_pos_[m] = pos(m, m);
}

void ArapHessian::AssembleLaplacian() {
  const lattice::LatticeModel& model = *model_;
  const int nl = model.NumNodes();
  const auto& off = model.NeighbourOffsets();
  const auto& w = model.NeighbourWeights();
  double* v = H_.valuePtr();
  std::fill(v, v + H_.nonZeros(), 0.0);
  for (int i = 0; i < nl; ++i) {
    const int d = off[i + 1] - off[i] + 1;
    const int* bp = &block_pos_[ring_off_[i]];
    // ring position 0 is i itself; positions 1.. are N_i in CSR order.
    for (int a = 1; a < d; ++a) {
      const double wij = w[off[i] + a - 1];
      const int j = model.NeighbourIndices()[off[i] + a - 1];
      for (int c = 0; c < 3; ++c) {
        v[bp[0] + c * col_len_[i] + c] += wij;           // L_ii
        v[bp[a * d + 0] + c * col_len_[i] + c] -= wij;   // L_ji: block (j, i)
      }
      (void)j;
    }
  }
}

bool ArapHessian::Assemble(const Points& s, const lattice::Rotations& R) {
  const lattice::LatticeModel& model = *model_;
  const int nl = model.NumNodes();
  SB_CHECK(s.cols() == nl && static_cast<int>(R.size()) == nl);
  AssembleLaplacian();
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  double* v = H_.valuePtr();
  bool ok = true;
  std::vector<Mat3> beta, T;
  std::vector<int> ring;
  for (int i = 0; i < nl; ++i) {
    Mat3 K;
    if (!RotationStiffness(model, s, R[i], i, &K)) {
      ok = false;
      continue;
    }
    const int d = off[i + 1] - off[i] + 1;
    beta.assign(d, Mat3::Zero());
    T.resize(d);
    ring.resize(d);
    ring[0] = i;
    const Mat3 RiT = R[i].transpose();
    for (int a = 1; a < d; ++a) {
      const int e = off[i] + a - 1;
      ring[a] = idx[e];
      beta[a] = -w[e] * Skew(su.col(i) - su.col(idx[e])) * RiT;
      beta[0] -= beta[a];
    }
    const Mat3 halfK = 0.5 * K;
    for (int b = 0; b < d; ++b) T[b] = halfK * beta[b];
    const int* bp = &block_pos_[ring_off_[i]];
    // The node's term is symmetric: block (b, a) = block (a, b)ᵀ, so each pair is computed once.
    for (int b = 0; b < d; ++b) {
      const int stride_b = col_len_[ring[b]];
      for (int a = 0; a <= b; ++a) {
        const Mat3 blk = beta[a].transpose() * T[b];
        double* base = v + bp[a * d + b];
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r) base[c * stride_b + r] -= blk(r, c);
        if (a == b) continue;
        const int stride_a = col_len_[ring[a]];
        double* mirror = v + bp[b * d + a];
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r) mirror[c * stride_a + r] -= blk(c, r);
      }
    }
  }
  const Eigen::Map<const Eigen::VectorXd> vals(v, H_.nonZeros());
  return ok && vals.allFinite();
}

}  // namespace sb::servo
