#include <catch2/catch.hpp>

#include <cstring>

#include "softbench/sim/sag_study.h"
#include "softbench/sim/world.h"

using namespace sb;
using namespace sb::sim;

namespace {

bool BitIdentical(const Points& a, const Points& b) {
  return a.cols() == b.cols() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

// Foam block held at its x-min face by one gripper.
int HoldEnd(SimWorld* w, const std::string& name, int end) {
  const auto nodes = SagGripNodes(w->spec(), w->mesh(), end, 0.0);
  Isometry3 X = Isometry3::Identity();
  Vec3 c = Vec3::Zero();
  for (int i : nodes) c += w->mesh().rest_nodes_W.col(i);
  X.translation() = c / nodes.size();
  return w->AddGripper({name, X, GraspSelector{nodes, 0, 0.0}});
}

double MaxGripError(const SimWorld& w, int g) {
  double e = 0;
  const Isometry3 X = w.GripperPose(g);
  const auto& nodes = w.GraspedNodes(g);
  for (size_t k = 0; k < nodes.size(); ++k)
    e = std::max(e, (w.NodePositions().col(nodes[k]) - X * w.GraspOffsets(g).col(k)).norm());
  return e;
}

}  // namespace

TEST_CASE("gripped nodes follow the gripper pose exactly under translation and rotation", "[sim][gripper]") {
  SimWorld w(FoamBlockSpec());
  const int g = HoldEnd(&w, "left", 0);
  REQUIRE(w.GraspedNodes(g).size() == 25);
  const Isometry3 X0 = w.GripperPose(g);
  const Twist V{Vec3(0.05, -0.02, 0.08), Vec3(0.4, -0.3, 0.6)};
  w.SetGripperTwist(g, V);
  const Points x0 = w.NodePositions();
  Isometry3 X_expected = X0;
  for (int k = 0; k < 30; ++k) {
    REQUIRE(w.Advance(w.options().dt).ok());
    X_expected = IntegrateTwist(X_expected, V, w.options().dt);
    CHECK(MaxGripError(w, g) < 1e-9);
  }
  CHECK((w.GripperPose(g).matrix() - X_expected.matrix()).norm() < 1e-12);
  // the pose really moved (rotation ≈ 0.19 rad) and so did the free far end: not vacuous
  CHECK(Eigen::AngleAxisd(w.GripperPose(g).linear() * X0.linear().transpose()).angle() > 0.15);
  const auto far = SagGripNodes(w.spec(), w.mesh(), 1, 0.0);
  CHECK((w.NodePositions().col(far[0]) - x0.col(far[0])).norm() > 0.01);
  // negative control: the checker detects a wrong pose
  Points moved = w.NodePositions();
  CHECK((moved.col(w.GraspedNodes(g)[0]) - X0 * w.GraspOffsets(g).col(0)).norm() > 1e-3);
}

TEST_CASE("quasi-static settle returns a state below the speed threshold", "[sim][settle]") {
  SimWorld w(FoamBlockSpec());
  HoldEnd(&w, "left", 0);
  SettleOptions so;
  so.speed_tol = 1e-3;
  const StepResult r = w.Settle(so);
  INFO(r.BriefReport());
  REQUIRE(r.status == SimStatus::kOk);
  CHECK(r.max_speed < so.speed_tol);
  CHECK(w.MaxFreeSpeed() < so.speed_tol);
  CHECK(r.window_motion < so.window_tol);
  CHECK(r.steps >= so.hold_steps);
  // it did move: the free end sagged from the straight rest shape
  const auto far = SagGripNodes(w.spec(), w.mesh(), 1, 0.0);
  CHECK(w.mesh().rest_nodes_W(2, far[0]) - w.NodePositions()(2, far[0]) > 1e-3);
  // a command then settle is also ok, and returns the twists to zero
  const StepResult c = w.Command({Twist{Vec3(0, 0, 0.05), Vec3(0, 0.3, 0)}}, 0.1);
  INFO(c.BriefReport());
  CHECK(c.ok());
  CHECK(w.GripperTwist(0).AsVector().norm() == 0.0);
}

TEST_CASE("settle with a too-small cap reports not settled", "[sim][settle]") {
  SimWorld w(FoamBlockSpec());
  HoldEnd(&w, "left", 0);
  SettleOptions so;
  so.max_time = 0.05;  // the block is still falling
  const StepResult r = w.Settle(so);
  CHECK(r.status == SimStatus::kNotSettled);
  CHECK_THAT(r.message, Catch::Contains("not settled"));
  CHECK(w.status() == SimStatus::kOk);  // not settling is not sticky
}

TEST_CASE("same inputs twice give bit-identical node positions", "[sim][determinism]") {
  auto run = [] {
    SimWorld w(FoamBlockSpec());
    const int g = HoldEnd(&w, "left", 0);
    w.SetGripperTwist(g, Twist{Vec3(0.02, 0, 0.05), Vec3(0, 0.3, 0.1)});
    w.Advance(0.2);
    return w.NodePositions();
  };
  const Points a = run(), b = run();
  CHECK(BitIdentical(a, b));
}

TEST_CASE("Clone continues bit-identically; a stiffness clone differs", "[sim][determinism]") {
  SimWorld w(FoamBlockSpec());
  const int g = HoldEnd(&w, "left", 0);
  const Twist V{Vec3(0.02, 0, 0.05), Vec3(0, 0.3, 0.1)};
  w.SetGripperTwist(g, V);
  w.Advance(0.1);
  auto c = w.Clone();
  REQUIRE(BitIdentical(c->NodePositions(), w.NodePositions()));
  CHECK(c->GripperTwist(g).v == V.v);
  w.Advance(0.1);
  c->Advance(0.1);
  CHECK(BitIdentical(c->NodePositions(), w.NodePositions()));
  CHECK((c->GripperPose(g).matrix() - w.GripperPose(g).matrix()).norm() == 0.0);
  CHECK(MaxGripError(*c, g) < 1e-9);

  Material soft = w.spec().material;
  soft.youngs_modulus *= 0.1;
  auto s = w.CloneWithMaterial(soft);
  CHECK(s->spec().material.youngs_modulus == Approx(1e4));
  w.Advance(0.1);
  s->Advance(0.1);
  CHECK((s->NodePositions() - w.NodePositions()).cwiseAbs().maxCoeff() > 1e-5);
}

TEST_CASE("release and re-grasp elsewhere (phases)", "[sim][gripper]") {
  SimWorld w(ClothSpec());
  const int a = HoldEnd(&w, "a", 0);
  const int b = HoldEnd(&w, "b", 1);
  REQUIRE(w.Settle().ok());
  const auto held_b = w.GraspedNodes(b);
  const double z_before = w.NodePositions()(2, held_b[0]);
  w.Release(b);
  CHECK(w.GraspedNodes(b).empty());
  w.Advance(0.2);
  CHECK(w.NodePositions()(2, held_b[0]) < z_before - 0.02);  // released edge falls
  // move the empty gripper to the current cloth centre and grasp the 4 nearest nodes
  Isometry3 X = Isometry3::Identity();
  X.translation() = w.NodePositions().rowwise().mean();
  w.SetGripperPose(b, X);
  w.Grasp(b, GraspSelector{{}, 4, 0.0});
  CHECK(w.GraspedNodes(b).size() == 4);
  w.SetGripperTwist(b, Twist{Vec3(0, 0, 0.1), Vec3::Zero()});
  REQUIRE(w.Advance(0.2).ok());
  CHECK(MaxGripError(w, b) < 1e-9);
  CHECK(MaxGripError(w, a) < 1e-9);
  // a grasp of nodes another gripper holds is refused, naming it
  CHECK_THROWS_WITH(w.Grasp(b, GraspSelector{{w.GraspedNodes(a)[0]}, 0, 0.0}), Catch::Contains("already held by gripper 'a'"));
  // teleporting a holding gripper is refused
  CHECK_THROWS_WITH(w.SetGripperPose(b, X), Catch::Contains("gripper 'b'.pose"));
}

TEST_CASE("a gripper that grasps no node is an error naming the gripper", "[sim][gripper][config]") {
  SimWorld w(FoamBlockSpec());
  Isometry3 far = Isometry3::Identity();
  far.translation() = Vec3(5, 5, 5);
  CHECK_THROWS_WITH(w.AddGripper({"lefty", far, GraspSelector{{}, 0, 0.01}}),
                    Catch::Contains("gripper 'lefty'.grasp.radius = 0.01") && Catch::Contains("grasps no node"));
  CHECK(w.NumGrippers() == 0);
  CHECK_THROWS_WITH(w.AddGripper({"g", far, GraspSelector{{}, -2, 0.0}}), Catch::Contains("gripper 'g'.grasp.k_nearest = -2"));
  CHECK_THROWS_WITH(w.AddGripper({"g", far, GraspSelector{{100000}, 0, 0.0}}), Catch::Contains("node_ids[] = 100000"));
  // negative control: the same radius at the block's corner grasps something
  Isometry3 corner = Isometry3::Identity();
  corner.translation() = w.mesh().rest_nodes_W.col(0);
  const int g = w.AddGripper({"lefty", corner, GraspSelector{{}, 0, 0.01}});
  CHECK(!w.GraspedNodes(g).empty());
}

TEST_CASE("bad world options throw naming the field and the value", "[sim][config]") {
  WorldOptions o;
  o.dt = -0.01;
  CHECK_THROWS_WITH(SimWorld(FoamBlockSpec(), o), Catch::Contains("world.dt = -0.01"));
  o = {};
  o.cg_tolerance = 0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("world.cg_tolerance = 0"));
  o = {};
  o.table.friction = -1;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("world.table.friction = -1"));
  SettleOptions s;
  s.hold_steps = 0;
  CHECK_THROWS_WITH(s.Validate(), Catch::Contains("settle.hold_steps = 0"));
  ObjectSpec bad = FoamBlockSpec();
  bad.material.poisson_ratio = 0.7;
  CHECK_THROWS_WITH(SimWorld(bad), Catch::Contains("object.material.poisson_ratio = 0.7"));
  CHECK_NOTHROW(WorldOptions{}.Validate());
}

TEST_CASE("an absurd configuration is reported as diverged, never NaN", "[sim][divergence]") {
  ObjectSpec s = FoamBlockSpec();
  s.material.youngs_modulus = 1e12;
  s.material.mass_damping = 0;
  WorldOptions o;
  o.dt = 0.5;
  SimWorld w(s, o);
  const int g = HoldEnd(&w, "left", 0);
  w.SetGripperTwist(g, Twist{Vec3(0, 0, 50.0), Vec3(0, 100.0, 0)});  // and a violent command
  const StepResult r = w.Advance(5.0);
  INFO(r.BriefReport());
  CHECK(r.status == SimStatus::kDiverged);
  CHECK(w.status() == SimStatus::kDiverged);
  CHECK_THAT(r.message, Catch::Contains("diverged"));
  CHECK(w.NodePositions().allFinite());
  CHECK(w.SurfaceMesh().V.allFinite());
  // the world refuses to step further
  const long steps = w.steps();
  const StepResult again = w.Advance(0.1);
  CHECK(again.status == SimStatus::kDiverged);
  CHECK(again.steps == 0);
  CHECK(w.steps() == steps);
  CHECK(w.Settle().status == SimStatus::kDiverged);
}

TEST_CASE("a runaway state injected by the caller is caught as divergence", "[sim][divergence]") {
  SimWorld w(FoamBlockSpec());
  HoldEnd(&w, "left", 0);
  REQUIRE(w.Advance(0.05).ok());  // negative control: normal stepping is ok
  Points v = w.NodeVelocities();
  v.col(w.NumNodes() - 1) = Vec3(0, 0, 1e4);
  w.SetNodeState(w.NodePositions(), v);  // caught at once (speed bound) ...
  CHECK(w.status() == SimStatus::kDiverged);
  const StepResult r = w.Advance(w.options().dt);  // ... and the world refuses to step
  CHECK(r.status == SimStatus::kDiverged);
  CHECK(r.steps == 0);
  CHECK(w.NodePositions().allFinite());
}

TEST_CASE("inverted tets beyond the bound are reported as divergence", "[sim][divergence]") {
  SimWorld w(FoamBlockSpec());
  HoldEnd(&w, "left", 0);
  // mirror every free node through a plane across the block: every free tet inverts
  Points x = w.NodePositions();
  for (int i = 0; i < x.cols(); ++i) x(1, i) = -x(1, i);
  const Points before = w.NodePositions();
  w.SetNodeState(x, Points::Zero(3, x.cols()));
  CHECK(w.status() == SimStatus::kDiverged);
  const StepResult r = w.Advance(w.options().dt);
  INFO(r.BriefReport());
  CHECK(r.status == SimStatus::kDiverged);
  CHECK_THAT(r.message, Catch::Contains("tets inverted"));
  CHECK((w.NodePositions() - before).norm() == 0.0);  // the last valid state is kept
  // negative control: a small, non-inverting perturbation is accepted
  SimWorld ok(FoamBlockSpec());
  HoldEnd(&ok, "left", 0);
  Points y = ok.NodePositions();
  y(2, y.cols() - 1) += 1e-4;
  ok.SetNodeState(y, Points::Zero(3, y.cols()));
  CHECK(ok.status() == SimStatus::kOk);
  CHECK(ok.NodePositions()(2, y.cols() - 1) == y(2, y.cols() - 1));
}

TEST_CASE("truth interface: surface and samples follow the nodes", "[sim][truth]") {
  for (ObjectKind kind : {ObjectKind::kFoamBlock, ObjectKind::kString, ObjectKind::kCloth}) {
    INFO(ToString(kind));
    SimWorld w(DefaultSpec(kind));
    SurfaceSampleOptions so;
    so.count = 200;
    const auto samples = w.SampleRestSurface(so);
    const Points p_rest = w.Evaluate(samples);
    CHECK((p_rest - EvaluateSamples(w.mesh().rest_surface_W, samples)).cwiseAbs().maxCoeff() < 1e-12);
    // rigid motion of every node by the gripper moves samples rigidly
    std::vector<int> all(w.NumNodes());
    for (int i = 0; i < w.NumNodes(); ++i) all[i] = i;
    const int g = w.AddGripper({"all", Isometry3::Identity(), GraspSelector{all, 0, 0.0}});
    const Twist V{Vec3(0.1, 0, 0), Vec3(0, 0, 0.5)};
    w.SetGripperTwist(g, V);
    REQUIRE(w.Advance(0.2).ok());
    const Isometry3 X = w.GripperPose(g);
    const Points p = w.Evaluate(samples);
    CHECK((p - X * p_rest).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((p - p_rest).cwiseAbs().maxCoeff() > 0.01);
    CHECK(w.SurfaceMesh().NumFaces() == w.mesh().rest_surface_W.NumFaces());
  }
}

TEST_CASE("a rope dropped on the table rests on it", "[sim][table]") {
  ObjectSpec s = RopeSpec();
  s.X_WO.translation() = Vec3(0, 0, 0.03);
  WorldOptions o;
  o.table.enabled = true;
  o.table.height = 0.0;
  SimWorld w(s, o);
  const StepResult r = w.Advance(0.4);  // free fall from 3 cm takes 0.08 s
  INFO(r.BriefReport());
  REQUIRE(r.ok());
  const double zmin = w.NodePositions().row(2).minCoeff();
  CHECK(zmin > -0.005);  // did not fall through (margin a few mm)
  CHECK(zmin < 0.01);    // did fall onto it
  // dragging it along the table in contact: a clone continues bit-identically
  const int g = w.AddGripper({"g", Isometry3::Identity(), GraspSelector{{}, 9, 0.0}});
  CHECK(w.GraspedNodes(g).size() == 9);
  w.SetGripperTwist(0, Twist{Vec3(0.05, 0.02, 0), Vec3(0, 0, 0.3)});
  const StepResult drag = w.Advance(0.1);
  INFO(drag.BriefReport());
  REQUIRE(drag.ok());
  auto c = w.Clone();
  w.Advance(0.1);
  c->Advance(0.1);
  CHECK(BitIdentical(w.NodePositions(), c->NodePositions()));
  // negative control: without the table it falls through z = 0
  SimWorld free_fall(s);
  free_fall.Advance(0.4);
  CHECK(free_fall.NodePositions().row(2).maxCoeff() < -0.1);
  // the string (no faces, node contacts only) lands too
  ObjectSpec str = StringSpec();
  str.X_WO.translation() = Vec3(0, 0, 0.03);
  SimWorld ws(str, o);
  REQUIRE(ws.Advance(0.4).ok());
  CHECK(ws.NodePositions().row(2).minCoeff() > -0.005);
  CHECK(ws.NodePositions().row(2).minCoeff() < 0.01);
}
