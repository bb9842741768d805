// Both baselines in closed loop on the engine (Bullet paper held at its short edges, OSMesa
// depth camera with D435 noise), outside the bench: the desired shape is made by lifting and
// twisting one gripper, the initial shape by moving it back, then the controller servoes.
// Scored on the simulator's surface samples, never on the controller's estimate.
#include <catch2/catch.hpp>
#include <cstdio>

#include "softbench/baselines/adaptive.h"
#include "softbench/baselines/pose_replay.h"
#include "softbench/render/depth_camera.h"
#include "softbench/render/primitives.h"
#include "softbench/sim/world.h"

using namespace sb;
using namespace sb::ctrl;

namespace {

struct EngineRun {
  double initial_rmse = 0, final_rmse = 0;  ///< true RMSE to the desired shape [m]
  bool done = false;
  std::string reason;
  int frames = 0;
};

EngineRun RunOnPaper(Controller& c, const char* name, int max_frames) {
  sim::SimWorld world(sim::PaperSpec(), sim::WorldOptions{});
  const double L = world.spec().size.x();
  for (int g = 0; g < 2; ++g) {
    sim::GripperSpec gs;
    gs.name = g == 0 ? "left" : "right";
    gs.X_WG.translation() = Vec3((g == 0 ? -1 : 1) * (L / 2 - 0.02), 0, world.spec().size.z() / 2);
    gs.grasp.radius = 0.015;
    world.AddGripper(gs);
  }
  sim::SurfaceSampleOptions so;
  so.count = 1000;
  so.seed = 7;
  const auto samples = world.SampleRestSurface(so);
  EpisodeInfo info;
  info.object_kind = "paper";
  info.rest_cloud = world.Evaluate(samples);
  for (int i = 0; i < info.rest_cloud.cols(); ++i) info.region.push_back(i);
  info.num_grippers = 2;
  info.gripper_names = {"left", "right"};
  info.dt = 0.1;
  info.threshold = 0.005;
  render::DepthCameraConfig cc;
  cc.noise = render::NoiseOptions::ForStream(cc.K);
  cc.keep_ids = {1};
  cc.seed = 3;
  render::DepthCamera camera(cc);
  info.camera.K = cc.K;
  info.camera.X_WC = LookAt(Vec3(0.0, -0.25, 0.56), Vec3(0, 0, 0.02), Vec3::UnitY());
  const TriangleMesh box = render::MakeBox(Vec3(0.02, 0.02, 0.02));

  auto poses = [&] { return std::vector<Isometry3>{world.GripperPose(0), world.GripperPose(1)}; };
  int frame_index = 0;
  double time = 0;
  auto observe = [&](const std::string& phase) {
    const TriangleMesh surf = world.SurfaceMesh();
    std::vector<render::MeshInstance> scene = {{&surf, Isometry3::Identity(), 1}};
    for (int g = 0; g < 2; ++g) scene.push_back({&box, world.GripperPose(g), static_cast<std::uint16_t>(10 + g)});
    REQUIRE(camera.Capture(info.camera.X_WC, scene, frame_index++).status == render::RenderStatus::kOk);
    Observation o;
    time += info.dt;
    o.time = time;
    o.phase = phase;
    o.cloud = &camera.cloud();
    o.X_WG = poses();
    return c.Observe(o);
  };
  auto command = [&](const std::vector<Twist>& V) {
    REQUIRE(world.Command(V, info.dt).status != sim::SimStatus::kDiverged);
  };

  c.Begin(info);
  Grasp grasp;
  grasp.X_WG = poses();
  for (const auto& X : grasp.X_WG) {
    std::vector<int> held;
    for (int i = 0; i < info.rest_cloud.cols(); ++i)
      if ((info.rest_cloud.col(i) - X.translation()).norm() < 0.015) held.push_back(i);
    grasp.held.push_back(held);
  }
  c.OnGrasp(grasp);
  REQUIRE(world.Settle().ok());
  observe("grasp");
  // Desired: the right gripper lifts 4 cm and turns 0.3 rad about x, the left one slides in 2 cm.
  std::vector<Twist> V(2);
  V[0].v = Vec3(0.02, 0, 0);
  V[1].v = Vec3(0, 0, 0.04);
  V[1].w = Vec3(0.3, 0, 0);
  for (int f = 0; f < 10; ++f) command(V), observe("desired");
  observe("desired_settle");
  c.OnDesiredShape();
  const Points truth_star = world.Evaluate(samples);
  // Initial: back to the grasp poses.
  for (auto& t : V) t.v = -t.v, t.w = -t.w;
  for (int f = 0; f < 10; ++f) command(V), observe("initial");
  observe("initial_settle");
  auto rmse = [&] { return std::sqrt((world.Evaluate(samples) - truth_star).colwise().squaredNorm().mean()); };
  EngineRun run;
  run.initial_rmse = rmse();
  c.OnServoStart();
  for (int f = 0; f < max_frames; ++f) {
    const Action a = c.Act(f * info.dt);
    REQUIRE(a.twists.size() == 2);
    if (a.done) {
      run.done = true;
      run.reason = a.reason;
      break;
    }
    command(a.twists);
    observe("servo");
    ++run.frames;
  }
  run.final_rmse = rmse();
  std::printf("%s: true RMSE %.2f -> %.2f mm in %d frames, %s\n", name, 1e3 * run.initial_rmse, 1e3 * run.final_rmse,
              run.frames, run.reason.c_str());
  return run;
}

}  // namespace

TEST_CASE("engine: pose-replay returns the paper to the desired shape", "[baselines][engine][slow]") {
  PoseReplayController c;
  const EngineRun r = RunOnPaper(c, "pose-replay", 300);
  CHECK(r.done);
  CHECK(r.initial_rmse > 0.01);
  CHECK(r.final_rmse < 0.2 * r.initial_rmse);
}

TEST_CASE("engine: adaptive reduces the true shape error of the paper", "[baselines][engine][slow]") {
  AdaptiveController c;
  const EngineRun r = RunOnPaper(c, "adaptive", 300);
  CHECK(r.done);
  CHECK(r.initial_rmse > 0.01);
  CHECK(r.final_rmse < 0.3 * r.initial_rmse);
}
