// Lattice build invariants (paper §III) over rope, sheet and volume fixtures.
#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "object_fixtures.h"
#include "softbench/lattice/lattice.h"

using namespace sb;
using namespace sb::lattice;
using sb::testing::ObjectFixture;

namespace {

double SignedVolume(const Points& s, const Eigen::Vector4i& t) {
  Mat3 T;
  T << s.col(t(1)) - s.col(t(0)), s.col(t(2)) - s.col(t(0)), s.col(t(3)) - s.col(t(0));
  return T.determinant() / 6.0;
}

struct MeshCheck {
  double min_volume = 1e300;
  double total_volume = 0.0;
  int faces_shared_by_more_than_two = 0;
  int boundary_faces = 0;
};

// Orientation, volume and face-conformity of a tet mesh: in a conforming mesh every
// triangle is used by one (boundary) or two (interior) tets.
MeshCheck CheckMesh(const Points& s, const Eigen::Matrix4Xi& tets) {
  MeshCheck c;
  std::map<std::array<int, 3>, int> faces;
  for (int t = 0; t < tets.cols(); ++t) {
    const double v = SignedVolume(s, tets.col(t));
    c.min_volume = std::min(c.min_volume, v);
    c.total_volume += v;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      int k = 0;
      for (int q = 0; q < 4; ++q)
        if (q != skip) f[k++] = tets(q, t);
      std::sort(f.begin(), f.end());
      ++faces[f];
    }
  }
  for (auto& [f, count] : faces) {
    if (count > 2) ++c.faces_shared_by_more_than_two;
    if (count == 1) ++c.boundary_faces;
  }
  return c;
}

// Boundary triangles of an unpruned nx×ny×nz Kuhn lattice: 2 per boundary cell face.
int ExpectedBoundaryFaces(const std::array<int, 3>& n) {
  const int cx = n[0] - 1, cy = n[1] - 1, cz = n[2] - 1;
  return 2 * 2 * (cx * cy + cy * cz + cz * cx);
}

bool ContainsMessage(const std::function<void()>& f, const std::string& text) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).find(text) != std::string::npos;
  }
  return false;
}

void CheckBindings(const LatticeModel& m) {
  const Points& p = m.RestPoints();
  const Points& s = m.RestNodes();
  double max_err = 0.0, max_sum_err = 0.0, min_bary = 1.0;
  for (int j = 0; j < m.NumPoints(); ++j) {
    const PointBinding& b = m.Bindings()[j];
    REQUIRE(b.tet >= 0);
    REQUIRE(b.tet < m.NumTets());
    CHECK(b.nodes == m.Tets().col(b.tet));
    Vec3 q = Vec3::Zero();
    for (int k = 0; k < 4; ++k) q += b.bary(k) * s.col(b.nodes(k));
    max_err = std::max(max_err, (q - p.col(j)).norm());
    max_sum_err = std::max(max_sum_err, std::abs(b.bary.sum() - 1.0));
    min_bary = std::min(min_bary, b.bary.minCoeff());
  }
  CHECK(max_err < 1e-12);
  CHECK(max_sum_err < 1e-12);
  CHECK(min_bary >= -1e-9);
  // The embedding and the binding matrix agree with the per-point binding.
  CHECK((m.Embed(s) - p).cwiseAbs().maxCoeff() < 1e-12);
  const Eigen::MatrixXd Bd = Eigen::MatrixXd(m.BindingMatrix());
  CHECK(((Bd * s.transpose()).transpose() - p).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((Bd.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
  int bound = 0;
  for (const auto& v : m.PointsInTet()) bound += static_cast<int>(v.size());
  CHECK(bound == m.NumPoints());
}

void CheckGraph(const LatticeModel& m) {
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  REQUIRE(static_cast<int>(off.size()) == m.NumNodes() + 1);
  // Neighbour sets are exactly the tet edges.
  std::set<std::pair<int, int>> edges;
  for (int t = 0; t < m.NumTets(); ++t)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (a != b) edges.insert({m.Tets()(a, t), m.Tets()(b, t)});
  std::set<std::pair<int, int>> graph;
  std::map<std::pair<int, int>, double> weight;
  for (int i = 0; i < m.NumNodes(); ++i)
    for (int k = off[i]; k < off[i + 1]; ++k) {
      graph.insert({i, idx[k]});
      weight[{i, idx[k]}] = w[k];
      CHECK(w[k] >= 0.0);
    }
  CHECK(graph == edges);
  double asym = 0.0;
  for (auto& [e, wij] : weight) asym = std::max(asym, std::abs(wij - weight[{e.second, e.first}]));
  CHECK(asym < 1e-12);
  // Laplacian: symmetric, zero row sums, off-diagonals −w.
  const Eigen::MatrixXd L = Eigen::MatrixXd(m.Laplacian());
  CHECK((L - L.transpose()).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(L.rowwise().sum().cwiseAbs().maxCoeff() < 1e-12);
  for (auto& [e, wij] : weight) CHECK(L(e.first, e.second) == Approx(-wij));
}

}  // namespace

TEST_CASE("Lattice build invariants on rope, sheet and volume", "[lattice]") {
  for (const ObjectFixture& f : sb::testing::AllObjects()) {
    for (EdgeWeights wts : {EdgeWeights::kUniform, EdgeWeights::kCotangent}) {
      DYNAMIC_SECTION(f.name << (wts == EdgeWeights::kUniform ? " uniform" : " cotangent")) {
        const Isometry3 X = sb::testing::SomePose();
        const Points p_W = X * f.p_u;
        LatticeOptions o = sb::testing::DefaultOptions(f);
        o.weights = wts;
        const LatticeModel m = LatticeModel::Build(p_W, o);
        REQUIRE(m.NumNodes() == f.nodes[0] * f.nodes[1] * f.nodes[2]);
        REQUIRE(m.NumTets() == 6 * (f.nodes[0] - 1) * (f.nodes[1] - 1) * (f.nodes[2] - 1));
        REQUIRE(m.NumPoints() == f.p_u.cols());

        const MeshCheck mc = CheckMesh(m.RestNodes(), m.Tets());
        CHECK(mc.min_volume > 0.0);
        CHECK(mc.total_volume == Approx(m.Extent().prod()).epsilon(1e-10));
        CHECK(mc.faces_shared_by_more_than_two == 0);
        CHECK(mc.boundary_faces == ExpectedBoundaryFaces(f.nodes));

        CheckBindings(m);
        CheckGraph(m);

        // Box: principal axes sorted by extent, margin 1 cm per side.
        const Mat3 A = m.FrameUL().linear();
        CHECK((A.transpose() * A - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-12);
        CHECK(A.determinant() == Approx(1.0));
        const Vec3 size_O = f.p_u.rowwise().maxCoeff() - f.p_u.rowwise().minCoeff();
        std::array<int, 3> order = {0, 1, 2};
        std::sort(order.begin(), order.end(), [&](int a, int b) { return size_O(a) > size_O(b); });
        for (int k = 0; k < 3; ++k) {
          CHECK(std::abs(A.col(k).dot(X.linear().col(order[k]))) == Approx(1.0).epsilon(1e-9));
          CHECK(m.Extent()(k) == Approx(size_O(order[k]) + 0.02).epsilon(1e-9));
        }
        // Nodes sit on the regular grid of the lattice frame.
        for (int i = 0; i < m.NumNodes(); ++i) {
          const Eigen::Vector3i g = m.GridIndex(i);
          CHECK(i == g.x() + f.nodes[0] * (g.y() + f.nodes[1] * g.z()));
          const Vec3 h = m.Extent().cwiseQuotient(Vec3(f.nodes[0] - 1, f.nodes[1] - 1, f.nodes[2] - 1));
          CHECK((m.FrameUL() * g.cast<double>().cwiseProduct(h) - m.RestNodes().col(i)).norm() < 1e-12);
        }
      }
    }
  }
}

TEST_CASE("Mesh checker detects a wrong orientation and a non-conforming mesh", "[lattice]") {
  // Negative control for CheckMesh: the same checks must fail on broken meshes.
  const ObjectFixture f = sb::testing::Volume();
  const LatticeModel m = LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
  Eigen::Matrix4Xi flipped = m.Tets();
  std::swap(flipped(2, 5), flipped(3, 5));
  CHECK(CheckMesh(m.RestNodes(), flipped).min_volume < 0.0);
  // Re-split cell 0 along a different diagonal (0–6 instead of 0–7 style): its faces no
  // longer match the neighbours', so boundary-face count goes up.
  Eigen::Matrix4Xi bad = m.Tets();
  const std::array<int, 3> n = f.nodes;
  auto id = [&](int x, int y, int z) { return x + n[0] * (y + n[1] * z); };
  // Cell (1,0,0) is mirrored along x only: replace its 6 tets by the unmirrored Kuhn split.
  const int cell = 1;
  const int c[8] = {id(1, 0, 0), id(2, 0, 0), id(1, 1, 0), id(2, 1, 0), id(1, 0, 1), id(2, 0, 1), id(1, 1, 1), id(2, 1, 1)};
  const int kt[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (int t = 0; t < 6; ++t) bad.col(6 * cell + t) << c[kt[t][0]], c[kt[t][1]], c[kt[t][2]], c[kt[t][3]];
  CHECK(CheckMesh(m.RestNodes(), bad).boundary_faces > ExpectedBoundaryFaces(n));
}

TEST_CASE("Uniform Laplacian of the rest lattice vanishes at interior nodes", "[lattice]") {
  // The mirrored Kuhn split makes every node's one-ring point-symmetric, so L s^u = 0 away
  // from the boundary (no preferred shear direction at rest).
  const ObjectFixture f = sb::testing::Volume();
  const LatticeModel m = LatticeModel::Build(sb::testing::SomePose() * f.p_u, sb::testing::DefaultOptions(f));
  const Eigen::MatrixXd Ls = Eigen::MatrixXd(m.Laplacian()) * m.RestNodes().transpose();
  int interior = 0;
  for (int i = 0; i < m.NumNodes(); ++i) {
    const Eigen::Vector3i g = m.GridIndex(i);
    bool inside = true;
    for (int k = 0; k < 3; ++k) inside = inside && g(k) > 0 && g(k) < f.nodes[k] - 1;
    if (!inside) continue;
    ++interior;
    CHECK(Ls.row(i).norm() < 1e-12);
  }
  CHECK(interior == (f.nodes[0] - 2) * (f.nodes[1] - 2) * (f.nodes[2] - 2));
}

TEST_CASE("Points on lattice nodes, edges and faces bind exactly", "[lattice]") {
  // A 3×3×3 lattice on the unit-ish cube with margin 0 and identity axes: put points at every
  // node, edge midpoint, face centre and cell centre of the grid (i/4 steps).
  LatticeOptions o;
  o.nodes = {3, 3, 3};
  o.margin = 0.0;
  o.axes = Mat3::Identity();
  Points P(3, 9 * 9 * 9);
  int k = 0;
  for (int z = 0; z < 9; ++z)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x) P.col(k++) = Vec3(0.1 * x / 8, 0.2 * y / 8, 0.3 * z / 8);
  const LatticeModel m = LatticeModel::Build(P, o);
  CheckBindings(m);
  // A node-coincident point has one barycentric equal to 1.
  const PointBinding& corner = m.Bindings()[9 * 9 * 9 - 1];
  CHECK(corner.bary.maxCoeff() == Approx(1.0));
}

TEST_CASE("Pruning drops empty cells and renumbers nodes", "[lattice]") {
  // An L-shaped object: two slabs meeting at a corner; the cells in the empty quadrant go.
  std::vector<Vec3> pts;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 4; ++j) {
      pts.emplace_back(0.01 * i, 0.01 * j, 0.0);  // along x
      pts.emplace_back(0.01 * j, 0.01 * i, 0.0);  // along y
    }
  Points P(3, pts.size());
  for (size_t j = 0; j < pts.size(); ++j) P.col(j) = pts[j];
  LatticeOptions o;
  o.nodes = {6, 6, 2};
  o.axes = Mat3::Identity();
  const LatticeModel full = LatticeModel::Build(P, o);
  o.prune_empty_cells = true;
  const LatticeModel pruned = LatticeModel::Build(P, o);
  CHECK(pruned.NumTets() < full.NumTets());
  CHECK(pruned.NumNodes() < full.NumNodes());
  CHECK(pruned.NumTets() % 6 == 0);
  // Every remaining tet's cell holds a point; renumbered nodes keep their grid position.
  for (int i = 0; i < pruned.NumNodes(); ++i) {
    const Eigen::Vector3i g = pruned.GridIndex(i);
    const int i_full = g.x() + 6 * (g.y() + 6 * g.z());
    CHECK((pruned.RestNodes().col(i) - full.RestNodes().col(i_full)).norm() < 1e-15);
  }
  const MeshCheck mc = CheckMesh(pruned.RestNodes(), pruned.Tets());
  CHECK(mc.min_volume > 0.0);
  CHECK(mc.faces_shared_by_more_than_two == 0);
  CheckBindings(pruned);
  CheckGraph(pruned);
  // Every node is used by some tet.
  std::vector<int> used(pruned.NumNodes(), 0);
  for (int t = 0; t < pruned.NumTets(); ++t)
    for (int q = 0; q < 4; ++q) used[pruned.Tets()(q, t)] = 1;
  CHECK(std::count(used.begin(), used.end(), 0) == 0);
  // Pruned lattice still embeds the points identically to the full one.
  CHECK((pruned.Embed(pruned.RestNodes()) - full.Embed(full.RestNodes())).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("Cotangent weights on cubic cells give the FEM stencil", "[lattice]") {
  // Linear FEM on Kuhn-split cubes: axis edges get weight h/… > 0, diagonals 0 (right
  // dihedral angles), and the weights reproduce linear functions at interior nodes.
  LatticeOptions o;
  o.nodes = {4, 4, 4};
  o.margin = 0.0;
  o.axes = Mat3::Identity();
  o.weights = EdgeWeights::kCotangent;
  Points P(3, 8);
  for (int c = 0; c < 8; ++c) P.col(c) = Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1) * 0.3;
  const LatticeModel m = LatticeModel::Build(P, o);
  CheckGraph(m);
  double sum = 0;
  for (double w : m.NeighbourWeights()) sum += w;
  CHECK(sum / m.NeighbourWeights().size() == Approx(1.0));
  const Eigen::MatrixXd Ls = Eigen::MatrixXd(m.Laplacian()) * m.RestNodes().transpose();
  const int interior[] = {1 + 4 * (1 + 4 * 1), 2 + 4 * (2 + 4 * 2)};
  for (int i : interior) CHECK(Ls.row(i).norm() < 1e-12);
}

TEST_CASE("Bad options and bad p_u give errors naming the field and value", "[lattice]") {
  const ObjectFixture f = sb::testing::Volume();
  LatticeOptions o;
  o.nodes = {8, 1, 4};
  CHECK(ContainsMessage([&] { o.Validate(); }, "lattice.nodes[1] = 1: must be >= 2"));
  CHECK(ContainsMessage([&] { LatticeModel::Build(f.p_u, o); }, "lattice.nodes[1] = 1"));
  o.nodes = {8, 4, 4};
  o.margin = -0.01;
  CHECK(ContainsMessage([&] { o.Validate(); }, "lattice.margin = -0.01"));
  o.margin = std::nan("");
  CHECK(ContainsMessage([&] { o.Validate(); }, "lattice.margin = nan"));
  o.margin = 0.01;
  o.axes = Mat3::Identity() * 2.0;
  CHECK(ContainsMessage([&] { o.Validate(); }, "lattice.axes"));
  Mat3 left = Mat3::Identity();
  left(2, 2) = -1;
  o.axes = left;
  CHECK(ContainsMessage([&] { o.Validate(); }, "right-handed"));
  o.axes.reset();
  CHECK_NOTHROW(o.Validate());
  o.nodes = {1000, 1000, 1000};
  CHECK(ContainsMessage([&] { o.Validate(); }, "total node count"));
  o.nodes = {8, 4, 4};

  CHECK(ContainsMessage([&] { LatticeModel::Build(Points(3, 0), o); }, "p_u.cols() = 0"));
  Points bad = f.p_u;
  bad(1, 17) = std::nan("");
  CHECK(ContainsMessage([&] { LatticeModel::Build(bad, o); }, "p_u[17]"));

  // Colinear points: PCA cannot orient the lattice around the line.
  Points line(3, 20);
  for (int j = 0; j < 20; ++j) line.col(j) = Vec3(0.01 * j, 0.02 * j, -0.005 * j);
  CHECK(ContainsMessage([&] { LatticeModel::Build(line, o); }, "colinear"));
  // ... but with explicit axes and a margin it is a valid (thin) lattice.
  LatticeOptions oa = o;
  oa.axes = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), Vec3(0.01, 0.02, -0.005)).toRotationMatrix();
  const LatticeModel ml = LatticeModel::Build(line, oa);
  CheckBindings(ml);
  // Coincident points.
  Points same = Points::Constant(3, 10, 0.3);
  CHECK(ContainsMessage([&] { LatticeModel::Build(same, o); }, "p_u"));
  // A flat sheet with margin 0 has no thickness.
  LatticeOptions o0;
  o0.margin = 0.0;
  CHECK(ContainsMessage([&] { LatticeModel::Build(sb::testing::Sheet().p_u, o0); }, "lattice extent[2] = 0"));
}
