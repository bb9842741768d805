// Planner of intermediate targets: ARAP interpolation, unwrap target, switching logic.
#include <catch2/catch.hpp>

#include "arap_plant.h"
#include "softbench/servo/planner.h"
#include "softbench/servo/servo.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

double MaxEdgeStrain(const lattice::LatticeModel& m, const Points& s) {
  double worst = 0.0;
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  for (int i = 0; i < m.NumNodes(); ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      const double l0 = (m.RestNodes().col(i) - m.RestNodes().col(j)).norm();
      worst = std::max(worst, std::abs((s.col(i) - s.col(j)).norm() / l0 - 1.0));
    }
  return worst;
}

std::vector<int> All(const lattice::LatticeModel& m) {
  std::vector<int> v(m.NumNodes());
  for (int i = 0; i < m.NumNodes(); ++i) v[i] = i;
  return v;
}

}  // namespace

TEST_CASE("ArapInterpolate: exact endpoints, rigid motions stay rigid, progressively closer targets", "[planner]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kRope);
  const Points& su = m.RestNodes();
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  X.translation() = Vec3(0.1, 0.2, 0.0);
  const Points rotated = X * su;
  CHECK((ArapInterpolate(m, su, rotated, 0.0) - su).norm() == 0.0);
  CHECK((ArapInterpolate(m, su, rotated, 1.0) - rotated).norm() == 0.0);
  const Points mid = ArapInterpolate(m, su, rotated, 0.5);
  CHECK(MaxEdgeStrain(m, mid) < 1e-9);
  // Negative control: linear interpolation of a 90° rotation shrinks edges by ~29 %.
  CHECK(MaxEdgeStrain(m, 0.5 * (su + rotated)) > 0.2);

  const Scene sc = MakeGrippers(m);
  const Equilibrium twisted = MakeEquilibrium(m, sc, Deform::kTwisted, 2.5);
  double prev = LatticeRmse(su, twisted.s, All(m));
  for (int k = 1; k <= 8; ++k) {
    const Points s = ArapInterpolate(m, su, twisted.s, k / 8.0);
    REQUIRE(s.allFinite());
    const double d = LatticeRmse(s, twisted.s, All(m));
    CHECK(d < prev);
    prev = d;
    CHECK(MaxEdgeStrain(m, s) < 0.2);
  }
  CHECK(prev == 0.0);
  CHECK_THROWS_WITH(ArapInterpolate(m, su, rotated, 1.5), Catch::Contains("planner.alpha = 1.5"));
  CHECK_THROWS(ArapInterpolate(m, su, Points(3, 2), 0.5));
}

TEST_CASE("UnwrapTarget is the rest lattice rigidly aligned to the current one", "[planner]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kSheet);
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(0.9, Vec3(1, 2, 0.5).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.4, -0.1, 0.8);
  const Points current = X * m.RestNodes();
  CHECK((UnwrapTarget(m, current) - current).cwiseAbs().maxCoeff() < 1e-9);
  const Equilibrium bent = MakeEquilibrium(m, MakeGrippers(m), Deform::kBent, 1.0);
  const Points u = UnwrapTarget(m, bent.s);
  CHECK(MaxEdgeStrain(m, u) < 1e-9);  // flat: the rest shape
  CHECK(LatticeRmse(u, bent.s, All(m)) < LatticeRmse(m.RestNodes(), bent.s, All(m)));
}

TEST_CASE("TargetPlanner: switches below the RMSE threshold and on stall; inserts interpolations and unwrap",
          "[planner]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Points A = MakeEquilibrium(m, sc, Deform::kBent, 0.5).s;
  const Points B = MakeEquilibrium(m, sc, Deform::kTwisted, 0.5).s;
  const std::vector<int> nodes = MakePartition(m, sc.gripped, {}, true).servoed;
  {
    TargetPlanner p(m, {A, B}, nodes);
    auto u = p.Update(m.RestNodes(), false);
    CHECK(u.index == 0);
    CHECK_FALSE(u.switched);
    CHECK_FALSE(u.is_final);
    Points nearA = A;
    nearA.array() += 0.005;  // RMSE 8.7 mm < 15 mm
    u = p.Update(nearA, false);
    CHECK(u.switched);
    CHECK(u.event == "reached");
    CHECK(u.index == 1);
    CHECK(u.is_final);
    CHECK((*u.target - B).norm() == 0.0);
    u = p.Update(B, false);  // the final target is never left
    CHECK(u.index == 1);
    CHECK_FALSE(u.switched);
  }
  {
    TargetPlanner p(m, {A, B}, nodes);
    p.Update(m.RestNodes(), false);
    auto u = p.Update(m.RestNodes(), true);
    CHECK(u.switched);
    CHECK(u.event == "stall");
    CHECK(u.index == 1);
  }
  {
    PlannerOptions o;
    o.max_step_angle = 0.1;
    TargetPlanner p(m, {B}, nodes, o);
    auto u = p.Update(m.RestNodes(), false);
    const int n = u.count;
    const int expect = static_cast<int>(std::ceil(MaxRotationAngle(m, m.RestNodes(), B) / 0.1));
    CHECK(n == expect);
    CHECK(p.Kinds().front() == "interpolated");
    CHECK(p.Kinds().back() == "user");
    double prev = 1e9;
    for (const Points& t : p.Sequence()) {
      REQUIRE(t.allFinite());
      const double d = LatticeRmse(t, B, nodes);
      CHECK(d < prev);
      prev = d;
    }
    // Walk the plan: each reached target advances by one.
    // (The first Update may already have switched: the first intermediate is within 15 mm of rest.)
    for (int k = u.index; k + 1 < n; ++k) {
      u = p.Update(p.Sequence()[u.index], false);
      CHECK(u.switched);
      CHECK(u.index == k + 1);
    }
    CHECK(u.is_final);
  }
  {
    PlannerOptions o;
    o.unwrap_on_stall = true;
    o.max_step_angle = 0.2;
    TargetPlanner p(m, {B}, nodes, o);
    const Points stuck = MakeEquilibrium(m, sc, Deform::kBent, 1.2).s;
    auto u = p.Update(stuck, false);
    const int before = u.count;
    u = p.Update(stuck, true);
    CHECK(u.event == "unwrap");
    CHECK(p.Kinds()[u.index] == "unwrap");
    CHECK(u.count == before + 1);
    u = p.Update(stuck, true);  // max_unwraps = 1: the next stall advances instead
    CHECK(u.event == "stall");
  }
  CHECK_THROWS_WITH(TargetPlanner(m, {}, nodes), Catch::Contains("servo.planner.targets.size = 0"));
  CHECK_THROWS_WITH(TargetPlanner(m, {Points(3, 2)}, nodes), Catch::Contains("servo.planner.targets[0].cols = 2"));
  PlannerOptions bad;
  bad.switch_rmse = 0.0;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("servo.planner.switch_rmse = 0"));
}

TEST_CASE("Planner + servo on the ARAP plant: walks the automatic plan in order and reaches the goal",
          "[planner][closed_loop][slow]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Points goal = MakeEquilibrium(m, sc, Deform::kTwisted, 1.5).s;
  const NodePartition part = MakePartition(m, sc.gripped, {}, true);
  PlannerOptions po;
  po.max_step_angle = 0.3;
  TargetPlanner planner(m, {goal}, part.servoed, po);
  ServoOptions so;
  so.control.gain = 2.0;
  so.control.max_linear_speed = 0.1;
  so.control.max_angular_speed = 1.0;
  ShapeServo servo(m, part, so);
  ArapPlant plant(m, sc);
  bool stalled = false, in_order = true;
  int last_index = 0, switches = 0;
  double final_rmse = 1e9;
  const double dt = 0.05;
  for (int k = 0; k < 400; ++k) {
    const PlannerUpdate u = planner.Update(plant.s(), stalled);
    in_order = in_order && u.index >= last_index;
    last_index = u.index;
    if (u.switched) {
      ++switches;
      servo.Reset();
    }
    ServoInput in;
    in.s = &plant.s();
    in.R = &plant.R();
    in.X_WG = plant.X_WG();
    in.target = u.target;
    in.time = k * dt;
    const ServoResult r = servo.Step(in);
    stalled = r.status == ServoStatus::kStalled;
    if (u.is_final) final_rmse = r.rmse;
    if (u.is_final && r.status == ServoStatus::kConverged) break;
    plant.Apply(r.twists, dt);
  }
  INFO("plan of " << planner.Sequence().size() << " targets, " << switches << " switches, final rmse " << final_rmse);
  CHECK(planner.Sequence().size() >= 3);
  CHECK(in_order);
  CHECK(last_index == static_cast<int>(planner.Sequence().size()) - 1);
  CHECK(final_rmse < so.converged_rmse);
}
