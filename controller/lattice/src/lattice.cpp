// Lattice build (paper §III): PCA box, mirrored Kuhn tetrahedralisation, tet-edge
// neighbour graph with weights, barycentric binding, optional pruning of empty cells.
#include "softbench/lattice/lattice.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "softbench/common/check.h"

namespace sb::lattice {
namespace {

// A point counts as inside a tet when every barycentric coordinate is >= -kBaryEps. The
// coordinates are kept as computed (not clamped) so that they reproduce the point exactly.
constexpr double kBaryEps = 1e-9;
// Upper bound on the node count: protects against overflowing int indices and absurd memory.
constexpr long long kMaxNodes = 10'000'000;

// The 6 Kuhn tets of the unit cube: corner index bit k is the offset along axis k. For a
// permutation (a, b, c) the tet walks 0 -> e_a -> e_a + e_b -> 7 (the main diagonal).
// All cells share the diagonal 0–7 in their local (possibly mirrored) frame, so the face
// diagonals of two neighbouring cells coincide and the mesh is conforming.
constexpr std::array<std::array<int, 4>, 6> kKuhnTets = {{
    {0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7},
}};

std::string PointString(int j, const Vec3& p) {
  std::ostringstream os;
  os << "p_u[" << j << "] (" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

// Principal axes of P, columns sorted by decreasing extent (max − min of the projections),
// made right-handed and sign-canonical (largest |component| positive) for reproducibility.
Mat3 PcaAxes(const Points& P) {
  const Vec3 c = P.rowwise().mean();
  const Points Q = P.colwise() - c;
  const Mat3 C = Q * Q.transpose() / static_cast<double>(P.cols());
  Eigen::SelfAdjointEigenSolver<Mat3> eig(C);
  SB_CHECK(eig.info() == Eigen::Success);
  const Vec3 ev = eig.eigenvalues();  // ascending
  // Colinear or coincident points: the 2nd principal direction is undefined, so the lattice
  // orientation around the line would be arbitrary. Ask for an explicit axes override.
  if (!(ev(1) > 1e-12 * ev(2)) || !(ev(2) > 0.0)) {
    std::ostringstream os;
    os << "eigenvalues of the covariance (" << ev(0) << ", " << ev(1) << ", " << ev(2) << ")";
    InvalidArgument("p_u", os.str(),
                    "points are colinear or coincident: the principal axes are undefined "
                    "(pass lattice.axes explicitly)");
  }
  Mat3 V = eig.eigenvectors();
  std::array<int, 3> order = {0, 1, 2};
  Vec3 extent;
  for (int k = 0; k < 3; ++k) {
    const Eigen::RowVectorXd proj = V.col(k).transpose() * Q;
    extent(k) = proj.maxCoeff() - proj.minCoeff();
  }
  // Sort by extent, ties broken by variance (the eigenvalue), largest first.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (extent(a) != extent(b)) return extent(a) > extent(b);
    return ev(a) > ev(b);
  });
  Mat3 A;
  for (int k = 0; k < 3; ++k) A.col(k) = V.col(order[k]);
  for (int k = 0; k < 2; ++k) {
    Eigen::Index imax;
    A.col(k).cwiseAbs().maxCoeff(&imax);
    if (A(imax, k) < 0) A.col(k) = -A.col(k);
  }
  A.col(2) = A.col(0).cross(A.col(1)).normalized();
  return A;
}

// Barycentric coordinates of p in the tet (a, b, c, d); returns false if degenerate.
bool Barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                 Eigen::Vector4d* bary) {
  Mat3 T;
  T << b - a, c - a, d - a;
  const Eigen::PartialPivLU<Mat3> lu(T);
  if (!(std::abs(T.determinant()) > 0.0)) return false;
  const Vec3 x = lu.solve(p - a);
  *bary << 1.0 - x.sum(), x;
  return true;
}

// Linear-FEM stiffness of one tet: K_ij = vol · ∇φ_i · ∇φ_j (the "cotangent" weights in 3D:
// −K_ij = (1/6) l_kl cot θ_kl with θ_kl the dihedral angle at the opposite edge).
Eigen::Matrix4d TetStiffness(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  Mat3 T;
  T << b - a, c - a, d - a;
  const double vol = std::abs(T.determinant()) / 6.0;
  const Mat3 Tinv = T.inverse();  // rows = gradients of φ_1..φ_3
  Eigen::Matrix<double, 4, 3> G;
  G.row(0) = -Tinv.colwise().sum();
  G.block<3, 3>(1, 0) = Tinv;
  return vol * G * G.transpose();
}

}  // namespace

void LatticeOptions::Validate(const std::string& prefix) const {
  long long total = 1;
  for (int k = 0; k < 3; ++k) {
    if (nodes[k] < 2) InvalidArgument(prefix + ".nodes[" + std::to_string(k) + "]", nodes[k], "must be >= 2");
    total *= nodes[k];
    if (total > kMaxNodes)
      InvalidArgument(prefix + ".nodes[" + std::to_string(k) + "]", nodes[k],
                      "total node count must be <= " + std::to_string(kMaxNodes));
  }
  if (!std::isfinite(margin) || margin < 0.0) InvalidArgument(prefix + ".margin", margin, "must be finite and >= 0 [m]");
  if (axes) {
    const Mat3& A = *axes;
    const double ortho = (A.transpose() * A - Mat3::Identity()).cwiseAbs().maxCoeff();
    const double det = A.determinant();
    if (!A.allFinite() || !(ortho < 1e-9) || !(det > 0.0)) {
      std::ostringstream os;
      os << "[max|AᵀA − I| = " << ortho << ", det = " << det << "]";
      InvalidArgument(prefix + ".axes", os.str(), "columns must be orthonormal and right-handed (det = +1)");
    }
  }
  if (weights != EdgeWeights::kUniform && weights != EdgeWeights::kCotangent)
    InvalidArgument(prefix + ".weights", static_cast<int>(weights), "must be kUniform or kCotangent");
}

LatticeModel LatticeModel::Build(const Points& p_u, const LatticeOptions& options) {
  options.Validate();
  const int n = static_cast<int>(p_u.cols());
  if (n < 4) InvalidArgument("p_u.cols()", n, "must be >= 4 points");
  for (int j = 0; j < n; ++j)
    if (!p_u.col(j).allFinite()) InvalidArgument(PointString(j, p_u.col(j)), "non-finite", "every rest point must be finite");

  LatticeModel m;
  m.options_ = options;
  m.p_u_ = p_u;

  // --- Box: axes (PCA or override), bounds along them, margin. ---
  const Mat3 A = options.axes ? *options.axes : PcaAxes(p_u);
  const Points q = A.transpose() * p_u;  // coordinates along the lattice axes
  const Vec3 qmin = q.rowwise().minCoeff(), qmax = q.rowwise().maxCoeff();
  const Vec3 lo = qmin.array() - options.margin;
  m.extent_ = (qmax - qmin).array() + 2.0 * options.margin;
  for (int k = 0; k < 3; ++k) {
    // A flat sheet with margin 0 has no thickness: no tet could have volume.
    if (!(m.extent_(k) > 1e-9 * std::max(1.0, m.extent_.maxCoeff())))
      InvalidArgument("lattice extent[" + std::to_string(k) + "]", m.extent_(k),
                      "must be > 0 [m] (p_u is flat along this axis; use lattice.margin > 0)");
  }
  m.X_UL_.setIdentity();
  m.X_UL_.linear() = A;
  m.X_UL_.translation() = A * lo;

  // --- Nodes. ---
  const int nx = options.nodes[0], ny = options.nodes[1], nz = options.nodes[2];
  const Vec3 h = m.extent_.cwiseQuotient(Vec3(nx - 1, ny - 1, nz - 1));
  const int nl_full = nx * ny * nz;
  auto node_id = [&](int ix, int iy, int iz) { return ix + nx * (iy + ny * iz); };
  Points s_full(3, nl_full);
  std::vector<Eigen::Vector3i> grid_full(nl_full);
  for (int iz = 0; iz < nz; ++iz)
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        const int i = node_id(ix, iy, iz);
        s_full.col(i) = m.X_UL_ * Vec3(ix * h.x(), iy * h.y(), iz * h.z());
        grid_full[i] = {ix, iy, iz};
      }

  // --- Tets: 6 Kuhn tets per cell, the cell mirrored along each axis whose cell index is odd
  // (so the diagonals alternate and the lattice has no preferred shear direction). ---
  const int ncx = nx - 1, ncy = ny - 1, ncz = nz - 1;
  const int ncells = ncx * ncy * ncz;
  Eigen::Matrix4Xi tets_full(4, 6 * ncells);
  for (int cz = 0; cz < ncz; ++cz)
    for (int cy = 0; cy < ncy; ++cy)
      for (int cx = 0; cx < ncx; ++cx) {
        const int cell = cx + ncx * (cy + ncy * cz);
        const int mx = cx & 1, my = cy & 1, mz = cz & 1;
        std::array<int, 8> corner;
        for (int c = 0; c < 8; ++c) {
          const int bx = ((c >> 0) & 1) ^ mx, by = ((c >> 1) & 1) ^ my, bz = ((c >> 2) & 1) ^ mz;
          corner[c] = node_id(cx + bx, cy + by, cz + bz);
        }
        for (int t = 0; t < 6; ++t) {
          Eigen::Vector4i tet(corner[kKuhnTets[t][0]], corner[kKuhnTets[t][1]], corner[kKuhnTets[t][2]],
                              corner[kKuhnTets[t][3]]);
          Mat3 T;
          T << s_full.col(tet(1)) - s_full.col(tet(0)), s_full.col(tet(2)) - s_full.col(tet(0)),
              s_full.col(tet(3)) - s_full.col(tet(0));
          if (T.determinant() < 0) std::swap(tet(2), tet(3));
          tets_full.col(6 * cell + t) = tet;
        }
      }

  // --- Binding: locate the cell from the grid coordinates, then the tet of that cell in
  // which the point is most inside (max of the min barycentric). A point on a shared face or
  // edge satisfies several tets; the choice is deterministic and all are exact. ---
  std::vector<PointBinding> bind(n);
  std::vector<char> cell_used(ncells, 0);
  for (int j = 0; j < n; ++j) {
    const Vec3 g = q.col(j) - lo;  // grid-frame coordinates [m]
    const int c3[3] = {std::clamp(static_cast<int>(std::floor(g.x() / h.x())), 0, ncx - 1),
                       std::clamp(static_cast<int>(std::floor(g.y() / h.y())), 0, ncy - 1),
                       std::clamp(static_cast<int>(std::floor(g.z() / h.z())), 0, ncz - 1)};
    const int cell = c3[0] + ncx * (c3[1] + ncy * c3[2]);
    double best = -std::numeric_limits<double>::infinity();
    for (int t = 0; t < 6; ++t) {
      const Eigen::Vector4i tet = tets_full.col(6 * cell + t);
      Eigen::Vector4d b;
      if (!Barycentric(p_u.col(j), s_full.col(tet(0)), s_full.col(tet(1)), s_full.col(tet(2)), s_full.col(tet(3)), &b))
        continue;
      if (b.minCoeff() > best) {
        best = b.minCoeff();
        bind[j].tet = 6 * cell + t;
        bind[j].nodes = tet;
        bind[j].bary = b;
      }
    }
    // Only reachable if the box does not contain the point (a bug in the box) or rounding at
    // a huge scale; the contract still says: name the point.
    if (!(best >= -kBaryEps))
      InvalidArgument(PointString(j, p_u.col(j)), "min barycentric " + std::to_string(best),
                      "must lie inside a lattice tet");
    cell_used[cell] = 1;
  }

  // --- Optional pruning: keep the tets of used cells, and the nodes they reference. ---
  std::vector<int> keep_tet;
  keep_tet.reserve(tets_full.cols());
  for (int cell = 0; cell < ncells; ++cell)
    if (!options.prune_empty_cells || cell_used[cell])
      for (int t = 0; t < 6; ++t) keep_tet.push_back(6 * cell + t);
  std::vector<int> node_new(nl_full, -1), tet_new(tets_full.cols(), -1);
  int nl = 0;
  if (options.prune_empty_cells) {
    std::vector<char> node_used(nl_full, 0);
    for (int t : keep_tet)
      for (int k = 0; k < 4; ++k) node_used[tets_full(k, t)] = 1;
    for (int i = 0; i < nl_full; ++i)
      if (node_used[i]) node_new[i] = nl++;
  } else {
    for (int i = 0; i < nl_full; ++i) node_new[i] = i;
    nl = nl_full;
  }
  m.s_u_.resize(3, nl);
  m.grid_index_.resize(nl);
  for (int i = 0; i < nl_full; ++i)
    if (node_new[i] >= 0) {
      m.s_u_.col(node_new[i]) = s_full.col(i);
      m.grid_index_[node_new[i]] = grid_full[i];
    }
  const int nt = static_cast<int>(keep_tet.size());
  m.tets_.resize(4, nt);
  for (int t = 0; t < nt; ++t) {
    tet_new[keep_tet[t]] = t;
    for (int k = 0; k < 4; ++k) m.tets_(k, t) = node_new[tets_full(k, keep_tet[t])];
  }
  m.points_in_tet_.assign(nt, {});
  for (int j = 0; j < n; ++j) {
    PointBinding& b = bind[j];
    b.tet = tet_new[b.tet];
    SB_CHECK(b.tet >= 0);
    for (int k = 0; k < 4; ++k) b.nodes(k) = node_new[b.nodes(k)];
    m.points_in_tet_[b.tet].push_back(j);
  }
  m.bindings_ = std::move(bind);

  // --- Neighbours from tet edges, with weights. ---
  std::vector<std::vector<std::pair<int, double>>> adj(nl);
  auto add_edge = [&](int a, int b, double w) {
    for (auto& [j, wj] : adj[a])
      if (j == b) {
        wj += w;
        return;
      }
    adj[a].push_back({b, w});
  };
  for (int t = 0; t < nt; ++t) {
    Eigen::Matrix4d K = Eigen::Matrix4d::Zero();
    if (options.weights == EdgeWeights::kCotangent)
      K = TetStiffness(m.s_u_.col(m.tets_(0, t)), m.s_u_.col(m.tets_(1, t)), m.s_u_.col(m.tets_(2, t)),
                       m.s_u_.col(m.tets_(3, t)));
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (a != b) add_edge(m.tets_(a, t), m.tets_(b, t), options.weights == EdgeWeights::kCotangent ? -K(a, b) : 0.0);
  }
  double wsum = 0.0;
  int wcount = 0;
  for (auto& row : adj) {
    std::sort(row.begin(), row.end());
    for (auto& [j, w] : row) {
      if (options.weights == EdgeWeights::kUniform) {
        w = 1.0;
      } else {
        w = std::max(w, 0.0);  // obtuse dihedrals give negative FEM weights: clamp
        wsum += w;
        ++wcount;
      }
    }
  }
  // Cotangent weights carry units [m]; normalise to mean 1 so that the balance between the
  // ARAP term and the data term (Γ, paper eq. 2) is comparable with uniform weights.
  const double wscale = (options.weights == EdgeWeights::kCotangent && wsum > 0) ? wcount / wsum : 1.0;
  m.nbr_offset_.assign(nl + 1, 0);
  for (int i = 0; i < nl; ++i) m.nbr_offset_[i + 1] = m.nbr_offset_[i] + static_cast<int>(adj[i].size());
  m.nbr_index_.resize(m.nbr_offset_[nl]);
  m.nbr_weight_.resize(m.nbr_offset_[nl]);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(m.nbr_offset_[nl] + nl);
  for (int i = 0; i < nl; ++i) {
    double diag = 0.0;
    for (int e = 0; e < static_cast<int>(adj[i].size()); ++e) {
      const int k = m.nbr_offset_[i] + e;
      m.nbr_index_[k] = adj[i][e].first;
      m.nbr_weight_[k] = adj[i][e].second * wscale;
      diag += m.nbr_weight_[k];
      trip.emplace_back(i, m.nbr_index_[k], -m.nbr_weight_[k]);
    }
    trip.emplace_back(i, i, diag);
  }
  m.L_.resize(nl, nl);
  m.L_.setFromTriplets(trip.begin(), trip.end());
  m.L_.makeCompressed();

  trip.clear();
  trip.reserve(4 * n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < 4; ++k) trip.emplace_back(j, m.bindings_[j].nodes(k), m.bindings_[j].bary(k));
  m.B_.resize(n, nl);
  m.B_.setFromTriplets(trip.begin(), trip.end());
  m.B_.makeCompressed();
  return m;
}

Points LatticeModel::Embed(const Points& s) const {
  Points p(3, NumPoints());
  Embed(s, &p);
  return p;
}

void LatticeModel::Embed(const Points& s, Points* p) const {
  SB_CHECK(s.cols() == NumNodes());
  if (p->cols() != NumPoints()) p->resize(3, NumPoints());
  for (int j = 0; j < NumPoints(); ++j) {
    const PointBinding& b = bindings_[j];
    p->col(j) = b.bary(0) * s.col(b.nodes(0)) + b.bary(1) * s.col(b.nodes(1)) + b.bary(2) * s.col(b.nodes(2)) +
                b.bary(3) * s.col(b.nodes(3));
  }
}

}  // namespace sb::lattice
