#include "softbench/sim/object_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include "softbench/common/check.h"

namespace sb::sim {
namespace {

// ---- tet construction -------------------------------------------------------------------

// Swaps two vertices of every negatively oriented tet: Bullet's deformable solver explodes
// on det(Dm) < 0 (docs/engine.md).
void OrientPositive(const Points& X, std::vector<std::array<int, 4>>* tets) {
  for (auto& t : *tets)
    if (SignedTetVolume(X.col(t[0]), X.col(t[1]), X.col(t[2]), X.col(t[3])) < 0) std::swap(t[2], t[3]);
}

Eigen::Matrix4Xi ToMatrix(const std::vector<std::array<int, 4>>& tets) {
  Eigen::Matrix4Xi T(4, static_cast<Eigen::Index>(tets.size()));
  for (size_t i = 0; i < tets.size(); ++i)
    for (int k = 0; k < 4; ++k) T(k, static_cast<Eigen::Index>(i)) = tets[i][k];
  return T;
}

// Hex grid nx×ny×nz (node i + nx(j + ny k)), each cell split into the 6 Kuhn tets around
// its main diagonal, the cell frame mirrored per axis by cell-index parity. The mirrored
// split is conforming (neighbours share the mirror of the common face) and symmetric, so
// a thin rope does not drift sideways as a single-orientation (chiral) split does.
std::vector<std::array<int, 4>> KuhnGridTets(int nx, int ny, int nz) {
  auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<std::array<int, 4>> tets;
  tets.reserve(static_cast<size_t>(6 * (nx - 1) * (ny - 1) * (nz - 1)));
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const int flip[3] = {i & 1, j & 1, k & 1};
        auto corner = [&](const int b[3]) {
          return id(i + (b[0] ^ flip[0]), j + (b[1] ^ flip[1]), k + (b[2] ^ flip[2]));
        };
        for (const auto& p : perms) {
          int b[3] = {0, 0, 0};
          std::array<int, 4> t;
          t[0] = corner(b);
          b[p[0]] = 1;
          t[1] = corner(b);
          b[p[1]] = 1;
          t[2] = corner(b);
          b[p[2]] = 1;
          t[3] = corner(b);
          tets.push_back(t);
        }
      }
  return tets;
}

// Splits prism (v0 v1 v2 bottom, v3 v4 v5 top, v{i+3} above v{i}) into 3 tets with the
// global-minimum-index rule (Dompierre et al. 1999): every quad face is cut by the diagonal
// through its smallest global index, so neighbouring prisms agree and the mesh is conforming.
void SplitPrism(const std::array<int, 6>& v, std::vector<std::array<int, 4>>* out) {
  static const int rot[6][6] = {{0, 1, 2, 3, 4, 5}, {1, 2, 0, 4, 5, 3}, {2, 0, 1, 5, 3, 4},
                                {3, 5, 4, 0, 2, 1}, {4, 3, 5, 1, 0, 2}, {5, 4, 3, 2, 1, 0}};
  const int imin = static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin());
  int V[6];
  for (int k = 0; k < 6; ++k) V[k] = v[rot[imin][k]];
  if (std::min(V[1], V[5]) < std::min(V[2], V[4])) {
    out->push_back({V[0], V[1], V[2], V[5]});
    out->push_back({V[0], V[1], V[5], V[4]});
    out->push_back({V[0], V[4], V[5], V[3]});
  } else {
    out->push_back({V[0], V[1], V[2], V[4]});
    out->push_back({V[0], V[4], V[2], V[5]});
    out->push_back({V[0], V[4], V[5], V[3]});
  }
}

// 2D mesh: a centre point plus `rings` scaled copies of a star-shaped closed outline
// (2×P, CCW). Returns points (2×(1 + rings·P)) and CCW triangles.
void RingMesh(const Eigen::Matrix2Xd& outline, int rings, Eigen::Matrix2Xd* pts, std::vector<std::array<int, 3>>* tris) {
  const int P = static_cast<int>(outline.cols());
  pts->resize(2, 1 + rings * P);
  pts->col(0).setZero();
  for (int r = 1; r <= rings; ++r)
    for (int i = 0; i < P; ++i) pts->col(1 + (r - 1) * P + i) = outline.col(i) * (double(r) / rings);
  auto id = [&](int r, int i) { return 1 + (r - 1) * P + ((i % P) + P) % P; };
  tris->clear();
  for (int i = 0; i < P; ++i) tris->push_back({0, id(1, i), id(1, i + 1)});
  for (int r = 1; r < rings; ++r)
    for (int i = 0; i < P; ++i) {
      // alternate the quad diagonal for a more isotropic mesh
      if (i % 2 == 0) {
        tris->push_back({id(r, i), id(r + 1, i), id(r + 1, i + 1)});
        tris->push_back({id(r, i), id(r + 1, i + 1), id(r, i + 1)});
      } else {
        tris->push_back({id(r, i), id(r + 1, i), id(r, i + 1)});
        tris->push_back({id(r, i + 1), id(r + 1, i), id(r + 1, i + 1)});
      }
    }
}

// Extrudes a 2D mesh into `layers` node layers; place(p2, layer) gives the 3D node.
template <typename Place>
void Extrude(const Eigen::Matrix2Xd& pts, const std::vector<std::array<int, 3>>& tris, int layers, Place place,
             Points* X, std::vector<std::array<int, 4>>* tets) {
  const int P = static_cast<int>(pts.cols());
  X->resize(3, P * layers);
  for (int l = 0; l < layers; ++l)
    for (int p = 0; p < P; ++p) X->col(l * P + p) = place(pts.col(p), l);
  tets->clear();
  for (int l = 0; l + 1 < layers; ++l)
    for (const auto& t : tris)
      SplitPrism({l * P + t[0], l * P + t[1], l * P + t[2], (l + 1) * P + t[0], (l + 1) * P + t[1], (l + 1) * P + t[2]},
                 tets);
}

// Boundary faces (appearing in exactly one tet), wound CCW seen from outside, in order
// of first appearance (deterministic).
std::vector<std::array<int, 3>> BoundaryFaces(const std::vector<std::array<int, 4>>& tets) {
  std::map<std::array<int, 3>, std::pair<int, int>> seen;  // sorted key -> (count, index)
  std::vector<std::array<int, 3>> faces;
  for (const auto& t : tets) {
    // outward faces of a positively oriented tet (a, b, c, d)
    const std::array<int, 3> f4[4] = {{t[0], t[2], t[1]}, {t[0], t[1], t[3]}, {t[0], t[3], t[2]}, {t[1], t[2], t[3]}};
    for (const auto& f : f4) {
      std::array<int, 3> key = f;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = seen.try_emplace(key, 0, static_cast<int>(faces.size()));
      if (inserted) faces.push_back(f);
      ++it->second.first;
    }
  }
  std::vector<std::array<int, 3>> out;
  for (size_t i = 0; i < faces.size(); ++i) {
    std::array<int, 3> key = faces[i];
    std::sort(key.begin(), key.end());
    if (seen[key].first == 1) out.push_back(faces[i]);
  }
  return out;
}

void FinishTetMesh(const ObjectSpec& spec, const Points& X_O, std::vector<std::array<int, 4>> tets, ObjectMesh* m,
                   bool reorient) {
  if (reorient) OrientPositive(X_O, &tets);
  const int N = static_cast<int>(X_O.cols());
  m->node_mass = Eigen::VectorXd::Zero(N);
  for (size_t t = 0; t < tets.size(); ++t) {
    const auto& v = tets[t];
    const double vol = SignedTetVolume(X_O.col(v[0]), X_O.col(v[1]), X_O.col(v[2]), X_O.col(v[3]));
    if (!(vol > 0.0))
      InvalidArgument("object.custom_tets[" + std::to_string(t) + "] volume", vol,
                      "must be > 0 (positively oriented, non-degenerate)");
    for (int k = 0; k < 4; ++k) m->node_mass[v[k]] += spec.material.density * vol / 4.0;
  }
  for (int i = 0; i < N; ++i)
    if (!(m->node_mass[i] > 0)) InvalidArgument("object.custom_nodes_O[" + std::to_string(i) + "]", "unused", "every node must belong to a tet");
  m->tets = ToMatrix(tets);
  m->rest_nodes_W = spec.X_WO * X_O;
  const auto faces = BoundaryFaces(tets);
  std::vector<int> to_surface(N, -1);
  m->surface_node.clear();
  for (const auto& f : faces)
    for (int v : f)
      if (to_surface[v] < 0) {
        to_surface[v] = static_cast<int>(m->surface_node.size());
        m->surface_node.push_back(v);
      }
  m->rest_surface_W.V.resize(3, static_cast<Eigen::Index>(m->surface_node.size()));
  for (size_t i = 0; i < m->surface_node.size(); ++i) m->rest_surface_W.V.col(i) = m->rest_nodes_W.col(m->surface_node[i]);
  m->rest_surface_W.F.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) m->rest_surface_W.F(k, f) = to_surface[faces[f][k]];
}

Points GridNodes(const ObjectSpec& s) {
  const int nx = s.nodes.x(), ny = s.nodes.y(), nz = s.nodes.z();
  Points X(3, nx * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = -0.5 * s.size.x() + s.size.x() * i / (nx - 1);
        const double y = -0.5 * s.size.y() + s.size.y() * j / (ny - 1);
        double top = s.size.z();
        if (s.kind == ObjectKind::kConvolutedFoam && s.bump_height > 0) {
          // egg-crate: peaks and valleys on a square pattern, valleys at the base thickness
          const double w = 2.0 * M_PI / s.bump_period;
          top += s.bump_height * 0.5 * (1.0 + std::cos(w * x) * std::cos(w * y));
        }
        X.col(i + nx * (j + ny * k)) = Vec3(x, y, top * k / (nz - 1));
      }
  return X;
}

Eigen::Matrix2Xd SoleOutline(const ObjectSpec& s) {
  const int P = s.nodes.x();
  Eigen::Matrix2Xd o(2, P);
  double ymax = 0;
  for (int i = 0; i < P; ++i) {
    const double th = 2.0 * M_PI * i / P;
    const double u = std::cos(th);  // −1 heel … +1 toe
    // widest at the ball of the foot (u ≈ 0.4), waisted at the arch, heel a bit narrower
    const double f = 0.8 + 0.2 * std::cos(1.6 * M_PI * (u - 0.4)) - 0.12 * std::max(0.0, -u);
    o.col(i) = Eigen::Vector2d(0.5 * s.size.x() * u, f * std::sin(th));
    ymax = std::max(ymax, std::abs(o(1, i)));
  }
  o.row(1) *= 0.5 * s.size.y() / ymax;
  return o;
}

void BuildTet(const ObjectSpec& s, ObjectMesh* m) {
  Points X;
  std::vector<std::array<int, 4>> tets;
  switch (s.kind) {
    case ObjectKind::kRope:
    case ObjectKind::kPaper:
    case ObjectKind::kFoamBlock:
    case ObjectKind::kConvolutedFoam:
      X = GridNodes(s);
      tets = KuhnGridTets(s.nodes.x(), s.nodes.y(), s.nodes.z());
      break;
    case ObjectKind::kShoeSole: {
      Eigen::Matrix2Xd pts;
      std::vector<std::array<int, 3>> tris;
      RingMesh(SoleOutline(s), s.nodes.y(), &pts, &tris);
      const int L = s.nodes.z();
      Extrude(pts, tris, L, [&](const Eigen::Vector2d& p, int l) { return Vec3(p.x(), p.y(), s.size.z() * l / (L - 1)); },
              &X, &tets);
      break;
    }
    case ObjectKind::kFoamCylinder: {
      const double R = 0.5 * s.size.y() / std::cos(M_PI / 8);  // circumradius of the octagon
      Eigen::Matrix2Xd oct(2, 8);
      for (int i = 0; i < 8; ++i) {
        const double a = M_PI / 8 * (1 + 2 * i);  // flats at top and bottom
        oct.col(i) = Eigen::Vector2d(R * std::cos(a), R * std::sin(a));
      }
      Eigen::Matrix2Xd pts;
      std::vector<std::array<int, 3>> tris;
      RingMesh(oct, s.nodes.y(), &pts, &tris);
      const int L = s.nodes.x();
      Extrude(pts, tris, L,
              [&](const Eigen::Vector2d& p, int l) {
                return Vec3(-0.5 * s.size.x() + s.size.x() * l / (L - 1), p.x(), 0.5 * s.size.y() + p.y());
              },
              &X, &tets);
      break;
    }
    case ObjectKind::kCustomTet:
      X = s.custom_nodes_O;
      for (Eigen::Index t = 0; t < s.custom_tets.cols(); ++t)
        tets.push_back({s.custom_tets(0, t), s.custom_tets(1, t), s.custom_tets(2, t), s.custom_tets(3, t)});
      FinishTetMesh(s, X, tets, m, /*reorient=*/false);  // user meshes are checked, not fixed
      return;
    default: SB_CHECK(false);
  }
  FinishTetMesh(s, X, tets, m, /*reorient=*/true);
}

void BuildCloth(const ObjectSpec& s, ObjectMesh* m) {
  const int nx = s.nodes.x(), ny = s.nodes.y();
  auto id = [&](int i, int j) { return i + nx * j; };
  Points X(3, nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      X.col(id(i, j)) = Vec3(-0.5 * s.size.x() + s.size.x() * i / (nx - 1), -0.5 * s.size.y() + s.size.y() * j / (ny - 1), 0);
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        tris.push_back({a, b, c});
        tris.push_back({a, c, d});
      } else {
        tris.push_back({a, b, d});
        tris.push_back({b, c, d});
      }
    }
  auto add = [&](int a, int b, bool bend) { m->springs.push_back({a, b, (X.col(a) - X.col(b)).norm(), bend}); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx) add(id(i, j), id(i + 1, j), false);
      if (j + 1 < ny) add(id(i, j), id(i, j + 1), false);
      if (i + 1 < nx && j + 1 < ny) {  // both shear diagonals: isotropic, no handedness
        add(id(i, j), id(i + 1, j + 1), false);
        add(id(i + 1, j), id(i, j + 1), false);
      }
      if (i + 2 < nx) add(id(i, j), id(i + 2, j), true);
      if (j + 2 < ny) add(id(i, j), id(i, j + 2), true);
    }
  // area-lumped masses
  m->node_mass = Eigen::VectorXd::Zero(nx * ny);
  const double area = s.size.x() * s.size.y();
  for (const auto& t : tris) {
    const double a = 0.5 * (X.col(t[1]) - X.col(t[0])).cross(X.col(t[2]) - X.col(t[0])).norm();
    for (int v : t) m->node_mass[v] += s.material.total_mass * a / area / 3.0;
  }
  m->rest_nodes_W = s.X_WO * X;
  m->surface_node.resize(nx * ny);
  for (int i = 0; i < nx * ny; ++i) m->surface_node[i] = i;
  m->rest_surface_W.V = m->rest_nodes_W;
  const Eigen::Index nf = static_cast<Eigen::Index>(tris.size());
  m->rest_surface_W.F.resize(3, 2 * nf);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto& t = tris[f];
    m->rest_surface_W.F.col(f) << t[0], t[1], t[2];       // top side (+z_O)
    m->rest_surface_W.F.col(nf + f) << t[0], t[2], t[1];  // bottom side
  }
}

void BuildString(const ObjectSpec& s, ObjectMesh* m) {
  const int n = s.nodes.x();
  const double r = 0.5 * s.size.y();
  Points X(3, n);
  for (int i = 0; i < n; ++i) X.col(i) = Vec3(-0.5 * s.size.x() + s.size.x() * i / (n - 1), 0, r);
  for (int i = 0; i + 1 < n; ++i) m->springs.push_back({i, i + 1, (X.col(i + 1) - X.col(i)).norm(), false});
  for (int i = 0; i + 2 < n; ++i) m->springs.push_back({i, i + 2, (X.col(i + 2) - X.col(i)).norm(), true});
  m->node_mass = Eigen::VectorXd::Constant(n, s.material.total_mass / (n - 1));
  m->node_mass[0] *= 0.5;
  m->node_mass[n - 1] *= 0.5;
  m->rest_nodes_W = s.X_WO * X;
  m->rest_surface_W = TubeAroundPolyline(m->rest_nodes_W, r, s.tube_sides);
}

}  // namespace

double SignedTetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

TriangleMesh TubeAroundPolyline(const Points& C, double radius, int sides, const Vec3* first_normal) {
  SB_CHECK(C.cols() >= 2 && sides >= 3);
  const int n = static_cast<int>(C.cols());
  TriangleMesh mesh;
  mesh.V.resize(3, n * sides + 2);
  Vec3 normal;
  for (int k = 0; k < n; ++k) {
    Vec3 t = C.col(std::min(k + 1, n - 1)) - C.col(std::max(k - 1, 0));
    t = t.norm() > 0 ? Vec3(t.normalized()) : Vec3::UnitX();
    if (k == 0) {
      if (first_normal) {
        normal = *first_normal;
      } else {  // the coordinate axis least aligned with the tangent, made orthogonal
        Eigen::Index ax;
        t.cwiseAbs().minCoeff(&ax);
        normal = Vec3::Unit(ax);
      }
    }
    normal = normal - normal.dot(t) * t;  // parallel transport (projection) along the curve
    normal = normal.norm() > 1e-12 ? Vec3(normal.normalized()) : Vec3(t.unitOrthogonal());
    const Vec3 binormal = t.cross(normal);
    for (int j = 0; j < sides; ++j) {
      const double phi = 2.0 * M_PI * j / sides;
      mesh.V.col(k * sides + j) = C.col(k) + radius * (std::cos(phi) * normal + std::sin(phi) * binormal);
    }
  }
  const int c0 = n * sides, c1 = n * sides + 1;
  mesh.V.col(c0) = C.col(0);
  mesh.V.col(c1) = C.col(n - 1);
  mesh.F.resize(3, 2 * (n - 1) * sides + 2 * sides);
  int f = 0;
  auto v = [&](int k, int j) { return k * sides + (j % sides); };
  for (int k = 0; k + 1 < n; ++k)
    for (int j = 0; j < sides; ++j) {
      mesh.F.col(f++) << v(k, j), v(k, j + 1), v(k + 1, j + 1);
      mesh.F.col(f++) << v(k, j), v(k + 1, j + 1), v(k + 1, j);
    }
  for (int j = 0; j < sides; ++j) {
    mesh.F.col(f++) << c0, v(0, j + 1), v(0, j);
    mesh.F.col(f++) << c1, v(n - 1, j), v(n - 1, j + 1);
  }
  return mesh;
}

ObjectMesh BuildObjectMesh(const ObjectSpec& spec) {
  spec.Validate();
  ObjectMesh m;
  if (spec.kind == ObjectKind::kCloth)
    BuildCloth(spec, &m);
  else if (spec.kind == ObjectKind::kString)
    BuildString(spec, &m);
  else
    BuildTet(spec, &m);
  return m;
}

}  // namespace sb::sim
