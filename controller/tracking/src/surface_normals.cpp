#include "softbench/tracking/surface_normals.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "softbench/common/check.h"
#include "softbench/tracking/neighbour_index.h"

namespace sb::tracking {

RestNormals EstimateRestNormals(const Points& p_u, int k, double probe_radius) {
  const int n = static_cast<int>(p_u.cols());
  if (k < 3) InvalidArgument("normals.k", k, "must be >= 3");
  if (n < k) InvalidArgument("p_u.cols()", n, "must be >= normals.k = " + std::to_string(k));
  if (!(probe_radius > 0)) InvalidArgument("normals.probe_radius", probe_radius, "must be > 0 [m]");
  RestNormals out;
  out.n_u.resize(3, n);
  out.two_sided.assign(n, 0);
  NeighbourIndex tree;
  tree.Build(p_u, -1, NeighbourIndex::kKNearest);
  std::vector<int> idx(k);
  std::vector<double> d2(k);
  for (int j = 0; j < n; ++j) {
    const int got = tree.KNearest(p_u.col(j), k, idx.data(), d2.data());
    Vec3 c = Vec3::Zero();
    for (int a = 0; a < got; ++a) c += p_u.col(idx[a]);
    c /= got;
    Mat3 C = Mat3::Zero();
    for (int a = 0; a < got; ++a) {
      const Vec3 d = p_u.col(idx[a]) - c;
      C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Mat3> eig(C);
    out.n_u.col(j) = eig.eigenvectors().col(0);
  }
  // Orientation: count the object points in the slab around the normal line on each side.
  // A closed surface has its opposite wall (and its own curvature) on the inside.
  const double r2 = probe_radius * probe_radius;
  const double eps = 1e-3 * probe_radius;
  for (int j = 0; j < n; ++j) {
    const Vec3 nj = out.n_u.col(j);
    int plus = 0, minus = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 d = p_u.col(i) - p_u.col(j);
      const double along = d.dot(nj);
      if ((d - along * nj).squaredNorm() > r2) continue;
      if (along > eps) ++plus;
      else if (along < -eps) ++minus;
    }
    if (plus > minus) out.n_u.col(j) = -nj;
    if (plus == 0 && minus == 0) out.two_sided[j] = 1;
  }
  return out;
}

NormalTransfer::NormalTransfer(const lattice::LatticeModel& model) : model_(&model) {
  const int nt = model.NumTets();
  Du_inv_.resize(nt);
  cof_.resize(nt);
  const Points& su = model.RestNodes();
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector4i v = model.Tets().col(t);
    Mat3 D;
    D << su.col(v(1)) - su.col(v(0)), su.col(v(2)) - su.col(v(0)), su.col(v(3)) - su.col(v(0));
    Du_inv_[t] = D.inverse();  // positive volume by construction
  }
}

void NormalTransfer::Apply(const Points& s, const Points& n_u, Points* n_c) {
  const lattice::LatticeModel& m = *model_;
  SB_CHECK(s.cols() == m.NumNodes() && n_u.cols() == m.NumPoints());
  if (n_c->cols() != m.NumPoints()) n_c->resize(3, m.NumPoints());
  for (int t = 0; t < m.NumTets(); ++t) {
    if (m.PointsInTet()[t].empty()) continue;
    const Eigen::Vector4i v = m.Tets().col(t);
    Mat3 D;
    D << s.col(v(1)) - s.col(v(0)), s.col(v(2)) - s.col(v(0)), s.col(v(3)) - s.col(v(0));
    const Mat3 F = D * Du_inv_[t];
    // cof(F) = det(F) F^{-T}: the normal transform up to scale, defined even when F is singular.
    Mat3 cof;
    cof.col(0) = F.col(1).cross(F.col(2));
    cof.col(1) = F.col(2).cross(F.col(0));
    cof.col(2) = F.col(0).cross(F.col(1));
    // Keep the outward sense for inverted tets too (det < 0 flips cof).
    cof_[t] = F.determinant() < 0 ? Mat3(-cof) : cof;
  }
  for (int j = 0; j < m.NumPoints(); ++j) {
    const Vec3 nn = cof_[m.Bindings()[j].tet] * n_u.col(j);
    const double len = nn.norm();
    n_c->col(j) = len > 1e-300 ? Vec3(nn / len) : Vec3(n_u.col(j));
  }
}

int SelectVisible(const Points& p, const Points& n, const std::vector<uint8_t>& two_sided, const Vec3& p_WC,
                  std::vector<int>* visible) {
  SB_CHECK(p.cols() == n.cols() && static_cast<Eigen::Index>(two_sided.size()) == p.cols());
  visible->clear();
  for (int j = 0; j < p.cols(); ++j)
    if (two_sided[j] || n.col(j).dot(p.col(j) - p_WC) < 0.0) visible->push_back(j);
  return static_cast<int>(visible->size());
}

}  // namespace sb::tracking
