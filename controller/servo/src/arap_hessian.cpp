#include "softbench/servo/arap_hessian.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "softbench/common/check.h"

namespace sb::servo {

namespace {

// One node's term of H (Assemble): for ring positions a <= b < d,
//   H(ring a, ring b) −= β_aᵀ T_b   and, for a != b, H(ring b, ring a) −= (β_aᵀ T_b)ᵀ,
// with β_a, T_b 3×3 given by rows padded to 4 (row k of β_a at beta[12a + 4k], lane 3 zero;
// T likewise). Block (a, b)'s entry (r, c) is v[bp[a·d + b] + c·stride[b] + r]. Plain C++: an
// AVX2 version measured at most 1.08x faster on the whole servo step.
void ArapNode(const double* beta, const double* T, int d, const int* bp, const int* stride, double* v) {
  for (int b = 0; b < d; ++b) {
    const double* tb = T + 12 * b;
    for (int a = 0; a <= b; ++a) {
      const double* ba = beta + 12 * a;
      double blk[3][3];  // blk[r][c] = Σ_k β_a(k, r) T_b(k, c)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) blk[r][c] = ba[r] * tb[c] + ba[4 + r] * tb[4 + c] + ba[8 + r] * tb[8 + c];
      double* base = v + bp[a * d + b];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) base[c * stride[b] + r] -= blk[r][c];
      if (a == b) continue;
      double* mirror = v + bp[b * d + a];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) mirror[c * stride[a] + r] -= blk[c][r];
    }
  }
}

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

ArapHessian::ArapHessian(const lattice::LatticeModel& model)
    : model_(&model) {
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
  AssembleLaplacian();
  lap_.assign(H_.valuePtr(), H_.valuePtr() + nnz);
  int dmax = 1;
  for (int i = 0; i < nl; ++i) dmax = std::max(dmax, off[i + 1] - off[i] + 1);
  beta_.assign(12 * dmax, 0.0);
  T_.assign(12 * dmax, 0.0);
  stride_.assign(dmax, 0);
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
  std::copy(lap_.begin(), lap_.end(), H_.valuePtr());  // L ⊗ I, then the node terms
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  double* v = H_.valuePtr();
  bool ok = true;
  // β_a = −w_a [u_a]× R_iᵀ (u_a = s^u_i − s^u_j) and T_a = ½ K β_a, written as rows padded to 4
  // (lane 3 stays 0) by hand: Eigen's 3×3 products are not inlined here and were measured to
  // cost several times the arithmetic.
  for (int i = 0; i < nl; ++i) {
    Mat3 K;
    if (!RotationStiffness(model, s, R[i], i, &K)) {
      ok = false;
      continue;
    }
    const int d = off[i + 1] - off[i] + 1;
    const Mat3& Ri = R[i];
    double hk[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) hk[r][c] = 0.5 * K(r, c);
    double b0[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    stride_[0] = col_len_[i];
    auto put = [&](int a, const double (&B)[3][3]) {
      double* pb = &beta_[12 * a];
      double* pt = &T_[12 * a];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) {
          pb[4 * k + c] = B[k][c];
          pt[4 * k + c] = hk[k][0] * B[0][c] + hk[k][1] * B[1][c] + hk[k][2] * B[2][c];
        }
    };
    for (int a = 1; a < d; ++a) {
      const int e = off[i] + a - 1;
      const Vec3 u = su.col(i) - su.col(idx[e]);
      double B[3][3];
      for (int c = 0; c < 3; ++c) {  // column c of [u]× R_iᵀ = u × (row c of R_i)
        const double x = Ri(c, 0), y = Ri(c, 1), z = Ri(c, 2);
        B[0][c] = -w[e] * (u.y() * z - u.z() * y);
        B[1][c] = -w[e] * (u.z() * x - u.x() * z);
        B[2][c] = -w[e] * (u.x() * y - u.y() * x);
      }
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) b0[k][c] -= B[k][c];
      put(a, B);
      stride_[a] = col_len_[idx[e]];
    }
    put(0, b0);
    // The node's term is symmetric: block (b, a) = block (a, b)ᵀ, so each pair is computed once.
    ArapNode(beta_.data(), T_.data(), d, &block_pos_[ring_off_[i]], stride_.data(), v);
  }
  const Eigen::Map<const Eigen::VectorXd> vals(v, H_.nonZeros());
  return ok && vals.allFinite();
}

}  // namespace sb::servo
