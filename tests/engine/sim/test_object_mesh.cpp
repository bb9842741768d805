// Mesh invariants over every object kind (libigl style: one property, all fixtures).
#include <catch2/catch.hpp>

#include <map>
#include <set>

#include "softbench/common/object_kinds.h"
#include "softbench/sim/object_mesh.h"

using namespace sb;
using namespace sb::sim;

namespace {

// Every registered kind (softbench/common/object_kinds.h).
const std::vector<ObjectKind> kAllKinds = [] {
  std::vector<ObjectKind> k;
  for (const auto& n : ObjectKindNames()) k.push_back(ParseObjectKind(n));
  return k;
}();

// Volume enclosed by a closed triangle mesh (divergence theorem); > 0 iff outward.
double EnclosedVolume(const TriangleMesh& m) {
  double v = 0;
  for (int f = 0; f < m.NumFaces(); ++f)
    v += m.V.col(m.F(0, f)).dot(m.V.col(m.F(1, f)).cross(m.V.col(m.F(2, f)))) / 6.0;
  return v;
}

double Area(const TriangleMesh& m) {
  double a = 0;
  for (int f = 0; f < m.NumFaces(); ++f)
    a += 0.5 * (m.V.col(m.F(1, f)) - m.V.col(m.F(0, f))).cross(m.V.col(m.F(2, f)) - m.V.col(m.F(0, f))).norm();
  return a;
}

// Every directed edge appears once and its reverse once: closed, consistently oriented.
bool ClosedAndConsistent(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < m.NumFaces(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{m.F(k, f), m.F((k + 1) % 3, f)}];
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("every object builds a valid mesh with positive tets and outward surface", "[sim][mesh]") {
  for (ObjectKind kind : kAllKinds) {
    ObjectSpec spec = DefaultSpec(kind);
    spec.X_WO.translation() = Vec3(0.1, -0.2, 0.3);
    spec.X_WO.linear() = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const ObjectMesh m = BuildObjectMesh(spec);
    INFO(ToString(kind));
    REQUIRE(m.NumNodes() > 0);
    REQUIRE(m.node_mass.size() == m.NumNodes());
    CHECK((m.node_mass.array() > 0).all());
    REQUIRE(m.rest_surface_W.NumFaces() > 0);
    CHECK(m.rest_surface_W.V.allFinite());
    if (IsTetKind(kind)) {
      double vol = 0;
      for (int t = 0; t < m.NumTets(); ++t) {
        const double v = SignedTetVolume(m.rest_nodes_W.col(m.tets(0, t)), m.rest_nodes_W.col(m.tets(1, t)),
                                         m.rest_nodes_W.col(m.tets(2, t)), m.rest_nodes_W.col(m.tets(3, t)));
        REQUIRE(v > 0);
        vol += v;
      }
      // conforming mesh: the boundary is closed, oriented, and encloses exactly the tets
      CHECK(ClosedAndConsistent(m.rest_surface_W));
      CHECK(EnclosedVolume(m.rest_surface_W) == Approx(vol).epsilon(1e-9));
      CHECK(m.node_mass.sum() == Approx(spec.material.density * vol).epsilon(1e-9));
      for (size_t i = 0; i < m.surface_node.size(); ++i)
        CHECK((m.rest_surface_W.V.col(i) - m.rest_nodes_W.col(m.surface_node[i])).norm() == 0.0);
    } else {
      CHECK(m.node_mass.sum() == Approx(spec.material.total_mass).epsilon(1e-12));
      CHECK_FALSE(m.springs.empty());
    }
  }
}

TEST_CASE("box-like meshes have the analytic volume and surface area", "[sim][mesh]") {
  const ObjectSpec foam = FoamBlockSpec();
  const ObjectMesh m = BuildObjectMesh(foam);
  const Vec3 s = foam.size;
  CHECK(EnclosedVolume(m.rest_surface_W) == Approx(s.prod()).epsilon(1e-9));
  // a non-conforming split would leave internal faces in the "boundary" and inflate this
  CHECK(Area(m.rest_surface_W) == Approx(2 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x())).epsilon(1e-9));
  CHECK(m.NumTets() == 6 * 15 * 4 * 4);

  const ObjectSpec cyl = FoamCylinderSpec();
  const ObjectMesh c = BuildObjectMesh(cyl);
  const double d = cyl.size.y(), side = d * std::tan(M_PI / 8);  // octagon across flats d
  const double oct_area = 2.0 * d * d * std::tan(M_PI / 8), perim = 8 * side;
  CHECK(EnclosedVolume(c.rest_surface_W) == Approx(oct_area * cyl.size.x()).epsilon(1e-9));
  CHECK(Area(c.rest_surface_W) == Approx(2 * oct_area + perim * cyl.size.x()).epsilon(1e-9));
}

TEST_CASE("shoe sole is an extruded non-convex outline, convoluted foam has bumps", "[sim][mesh]") {
  const ObjectSpec sole = ShoeSoleSpec();
  const ObjectMesh m = BuildObjectMesh(sole);
  const Aabb box = BoundingBox(m.rest_nodes_W);
  CHECK(box.max.x() - box.min.x() == Approx(sole.size.x()).epsilon(1e-9));
  CHECK(box.max.y() - box.min.y() == Approx(sole.size.y()).epsilon(0.02));
  // not a box: the outline fills clearly less than its bounding rectangle, and is
  // waisted (narrower at the arch than at the ball of the foot)
  CHECK(EnclosedVolume(m.rest_surface_W) < 0.85 * (box.max - box.min).prod());
  auto half_width_at = [&](double x) {
    double w = 0;
    for (int i = 0; i < m.NumNodes(); ++i)
      if (std::abs(m.rest_nodes_W(0, i) - x) < 0.02) w = std::max(w, std::abs(m.rest_nodes_W(1, i)));
    return w;
  };
  CHECK(half_width_at(-0.03) < 0.9 * half_width_at(0.056));

  const ObjectSpec cf = ConvolutedFoamSpec();
  const ObjectMesh c = BuildObjectMesh(cf);
  const Aabb cb = BoundingBox(c.rest_nodes_W);
  CHECK(cb.max.z() == Approx(cf.size.z() + cf.bump_height).epsilon(1e-3));
  CHECK(EnclosedVolume(c.rest_surface_W) < (cb.max - cb.min).prod() * 0.9);
}

TEST_CASE("cloth surface has both sides, string tube is closed and outward", "[sim][mesh]") {
  const ObjectMesh cloth = BuildObjectMesh(ClothSpec());
  const int nf = cloth.rest_surface_W.NumFaces();
  REQUIRE(nf % 2 == 0);
  for (int f = 0; f < nf / 2; ++f) {
    CHECK(cloth.rest_surface_W.F(0, f) == cloth.rest_surface_W.F(0, nf / 2 + f));
    CHECK(cloth.rest_surface_W.F(1, f) == cloth.rest_surface_W.F(2, nf / 2 + f));
  }
  const ObjectSpec ss = StringSpec();
  const ObjectMesh str = BuildObjectMesh(ss);
  CHECK(ClosedAndConsistent(str.rest_surface_W));
  const double r = 0.5 * ss.size.y();
  const double polygon_area = 0.5 * ss.tube_sides * r * r * std::sin(2 * M_PI / ss.tube_sides);
  CHECK(EnclosedVolume(str.rest_surface_W) == Approx(polygon_area * ss.size.x()).epsilon(1e-6));
}

TEST_CASE("custom tet meshes: an inverted tet is rejected naming the tet and its volume", "[sim][mesh][config]") {
  ObjectSpec s;
  s.kind = ObjectKind::kCustomTet;
  s.custom_nodes_O.resize(3, 5);
  s.custom_nodes_O << 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1;
  s.custom_tets.resize(4, 2);
  s.custom_tets.col(0) << 0, 1, 2, 3;  // positive
  s.custom_tets.col(1) << 1, 2, 3, 4;
  const double v1 = SignedTetVolume(s.custom_nodes_O.col(1), s.custom_nodes_O.col(2), s.custom_nodes_O.col(3),
                                    s.custom_nodes_O.col(4));
  if (v1 > 0) std::swap(s.custom_tets(2, 1), s.custom_tets(3, 1));  // make tet 1 inverted
  CHECK_THROWS_WITH(BuildObjectMesh(s), Catch::Contains("object.custom_tets[1] volume = -") &&
                                            Catch::Contains("must be > 0"));
  std::swap(s.custom_tets(2, 1), s.custom_tets(3, 1));  // negative control: fixed mesh builds
  CHECK_NOTHROW(BuildObjectMesh(s));
}

TEST_CASE("bad object configs throw naming the field and the value", "[sim][config]") {
  ObjectSpec s = FoamBlockSpec();
  s.material.youngs_modulus = -5;
  CHECK_THROWS_WITH(BuildObjectMesh(s), Catch::Contains("object.material.youngs_modulus = -5"));
  s = FoamBlockSpec();
  s.material.poisson_ratio = 0.5;
  CHECK_THROWS_WITH(BuildObjectMesh(s), Catch::Contains("object.material.poisson_ratio = 0.5"));
  s = RopeSpec();
  s.nodes.x() = 0;
  CHECK_THROWS_WITH(BuildObjectMesh(s), Catch::Contains("object.nodes.x = 0"));
  s = ClothSpec();
  s.material.total_mass = 0;
  CHECK_THROWS_WITH(BuildObjectMesh(s), Catch::Contains("object.material.total_mass = 0"));
  s = ClothSpec();
  s.material.stretch_stiffness = -1;
  CHECK_THROWS_WITH(s.Validate("cloth"), Catch::Contains("cloth.material.stretch_stiffness = -1"));
  CHECK_THROWS_WITH(ParseObjectKind("jelly"), Catch::Contains("object.kind = jelly"));
  for (ObjectKind k : kAllKinds) CHECK(ParseObjectKind(ToString(k)) == k);
  CHECK_NOTHROW(FoamBlockSpec().Validate());  // negative control
}

TEST_CASE("object kinds: the engine's enum follows the registry, names and families agree", "[sim][config]") {
  const auto& reg = ObjectKindRegistry();
  REQUIRE(reg.size() == static_cast<size_t>(ObjectKind::kCustomTet));
  for (size_t i = 0; i < reg.size(); ++i) {
    const ObjectKind k = static_cast<ObjectKind>(i);
    CHECK(ToString(k) == reg[i].name);
    CHECK(ParseObjectKind(reg[i].name) == k);
    CHECK(IsTetKind(k) == reg[i].tet);
    CHECK(IsTetKind(k) == (BuildObjectMesh(DefaultSpec(k)).tets.cols() > 0));  // the family is the mesh's
  }
  CHECK(ToString(ObjectKind::kCustomTet) == "custom");
  CHECK(IsLinearObjectKind("rope"));
  CHECK(IsLinearObjectKind("string"));
  CHECK_FALSE(IsLinearObjectKind("paper"));  // negative controls
  CHECK_FALSE(IsLinearObjectKind("jelly"));
  CHECK(FindObjectKind("jelly") == nullptr);
}
