#include <catch2/catch.hpp>

#include "softbench/sim/object_mesh.h"
#include "softbench/sim/surface_sampler.h"

using namespace sb;
using namespace sb::sim;

TEST_CASE("surface samples are deterministic, valid barycentrics, seed-dependent", "[sim][samples]") {
  const ObjectMesh m = BuildObjectMesh(FoamBlockSpec());
  SurfaceSampleOptions o;
  o.count = 500;
  o.seed = 7;
  const auto a = SampleSurface(m.rest_surface_W, o);
  const auto b = SampleSurface(m.rest_surface_W, o);
  REQUIRE(a.size() == 500);
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].face == b[i].face);
    CHECK((a[i].bary - b[i].bary).norm() == 0.0);
    CHECK(a[i].bary.minCoeff() >= 0.0);
    CHECK(a[i].bary.sum() == Approx(1.0).epsilon(1e-12));
  }
  o.seed = 8;
  const auto c = SampleSurface(m.rest_surface_W, o);
  int same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += a[i].face == c[i].face;
  CHECK(same < 50);
  // evaluated points lie on the rest surface box
  const Points P = EvaluateSamples(m.rest_surface_W, a);
  const Aabb box = BoundingBox(m.rest_nodes_W);
  for (int i = 0; i < P.cols(); ++i) {
    const Vec3 lo = P.col(i) - box.min, hi = box.max - P.col(i);
    CHECK(std::min(lo.minCoeff(), hi.minCoeff()) == Approx(0.0).margin(1e-12));
  }
}

TEST_CASE("facing filter keeps only faces towards the direction (rope semi-cylinder)", "[sim][samples]") {
  const ObjectMesh m = BuildObjectMesh(StringSpec());
  SurfaceSampleOptions o;
  o.count = 400;
  auto normal_z = [&](const SurfaceSample& s) {
    const auto& V = m.rest_surface_W.V;
    const auto& F = m.rest_surface_W.F;
    return (V.col(F(1, s.face)) - V.col(F(0, s.face))).cross(V.col(F(2, s.face)) - V.col(F(0, s.face))).normalized().z();
  };
  const auto all = SampleSurface(m.rest_surface_W, o);
  int below = 0;
  for (const auto& s : all) below += normal_z(s) < 0;
  CHECK(below > 100);  // negative control: unfiltered samples cover the underside
  o.facing_W = Vec3(0, 0, 1);
  const auto top = SampleSurface(m.rest_surface_W, o);
  for (const auto& s : top) CHECK(normal_z(s) > 0);
  o.facing_W = Vec3(0, 0, 0);
  CHECK_THROWS_WITH(SampleSurface(m.rest_surface_W, o), Catch::Contains("samples.facing_W.norm = 0"));
  o.facing_W.reset();
  o.count = 0;
  CHECK_THROWS_WITH(SampleSurface(m.rest_surface_W, o), Catch::Contains("samples.count = 0"));
}
