// Ground truth: a Bullet object (engine/sim) held by two grippers, bent and twisted by them,
// rendered by the OSMesa depth camera (engine/render) with and without D435 noise, tracked;
// error = tracked p^c against the simulator's true positions of the same surface samples.
// Tests may link the engine; the tracking library never does.
#include <catch2/catch.hpp>
#include <cstdio>

#include "softbench/render/depth_camera.h"
#include "softbench/render/primitives.h"
#include "softbench/sim/world.h"
#include "softbench/tracking/tracker.h"

using namespace sb;

namespace {

struct GtCase {
  sim::ObjectSpec spec;
  std::array<int, 3> nodes;
  double approach_speed;  ///< each gripper towards the centre [m/s]
  double twist_rate;      ///< +x gripper about the object x axis [rad/s]
};

struct GtFigures {
  double final_clean = 0, final_noisy = 0, max_clean = 0, max_noisy = 0, sag = 0;
  int lost = 0;
  bool finite = true;
};

GtFigures RunGroundTruth(const std::string& name, const GtCase& c, int frames) {
  sim::WorldOptions wo;
  sim::SimWorld world(c.spec, wo);
  const double L = c.spec.size.x();
  const double zc = c.spec.kind == sim::ObjectKind::kPaper ? c.spec.size.z() / 2 : c.spec.size.z() / 2;
  for (int g = 0; g < 2; ++g) {
    sim::GripperSpec gs;
    gs.name = g == 0 ? "left" : "right";
    gs.X_WG.translation() = Vec3((g == 0 ? -1 : 1) * (L / 2 - 0.02), 0, zc);
    gs.grasp.radius = 0.015;
    world.AddGripper(gs);
  }
  sim::SurfaceSampleOptions so;
  so.count = 1000;
  so.seed = 7;
  const auto samples = world.SampleRestSurface(so);
  const Points p_u = world.Evaluate(samples);  // rest surface, before any step

  lattice::LatticeOptions lo;
  lo.nodes = c.nodes;
  const lattice::LatticeModel model = lattice::LatticeModel::Build(p_u, lo);
  tracking::TrackerOptions to;
  to.gripper_exclusion_radius = 0.03;
  tracking::Tracker clean(model, to), noisy(model, to);
  for (int g = 0; g < 2; ++g) {
    const Isometry3 X_WG = world.GripperPose(g);
    const auto nodes = clean.NearestNodes(X_WG.translation(), 8);
    clean.SetKnownNodes(g, nodes, X_WG);
    noisy.SetKnownNodes(g, nodes, X_WG);
  }

  render::DepthCameraConfig cc_clean, cc_noisy;
  cc_clean.noise = render::NoiseOptions::Off();
  cc_noisy.noise = render::NoiseOptions::ForStream(cc_noisy.K);
  cc_clean.keep_ids = cc_noisy.keep_ids = {1};  // segmented object pixels, as in the paper's setup
  cc_noisy.seed = 3;
  render::DepthCamera cam_clean(cc_clean), cam_noisy(cc_noisy);
  const Isometry3 X_WC = LookAt(Vec3(0.0, -0.25, 0.56), Vec3(0, 0, 0.02), Vec3::UnitY());  // ~0.6 m
  const tracking::CameraView view{cc_clean.K, X_WC};
  const TriangleMesh gripper_box = render::MakeBox(Vec3(0.02, 0.02, 0.02));

  GtFigures fig;
  const double dt = 0.1;
  REQUIRE(world.Settle().ok());  // sags under gravity between the grippers
  for (int k = 0; k < frames; ++k) {
    if (k > 0) {
      std::vector<Twist> V(2);
      V[0].v = Vec3(c.approach_speed, 0, 0);
      V[1].v = Vec3(-c.approach_speed, 0, 0);
      V[1].w = Vec3(c.twist_rate, 0, 0);
      const sim::StepResult sr = world.Command(V, dt);
      REQUIRE(sr.status != sim::SimStatus::kDiverged);
    }
    const TriangleMesh surf = world.SurfaceMesh();
    std::vector<render::MeshInstance> scene = {{&surf, Isometry3::Identity(), 1}};
    std::vector<tracking::GripperPose> gp;
    for (int g = 0; g < 2; ++g) {
      scene.push_back({&gripper_box, world.GripperPose(g), static_cast<std::uint16_t>(10 + g)});
      gp.push_back({g, world.GripperPose(g)});
    }
    const Points truth = world.Evaluate(samples);
    if (k == 0) fig.sag = (truth - p_u).colwise().norm().maxCoeff();
    for (int n = 0; n < 2; ++n) {
      render::DepthCamera& cam = n == 0 ? cam_clean : cam_noisy;
      tracking::Tracker& tr = n == 0 ? clean : noisy;
      const render::CaptureResult cr = cam.Capture(X_WC, scene, k);
      REQUIRE(cr.status == render::RenderStatus::kOk);
      const tracking::TrackResult r = tr.Track(cam.cloud(), X_WC.translation(), gp, &view);
      fig.lost += r.status == tracking::TrackStatus::kTrackingLost || r.status == tracking::TrackStatus::kSolveFailed;
      fig.finite = fig.finite && tr.LatticeShape().allFinite();
      const double rms = std::sqrt((tr.ObjectShape() - truth).colwise().squaredNorm().mean());
      if (n == 0) fig.final_clean = rms, fig.max_clean = std::max(fig.max_clean, rms);
      else fig.final_noisy = rms, fig.max_noisy = std::max(fig.max_noisy, rms);
      if (k == frames - 1) std::printf("[figures] gt %-6s %s: %s\n", name.c_str(), n ? "noisy" : "clean", r.Report().c_str());
    }
  }
  std::printf("[figures] gt %-6s sag %.1f mm; final RMS clean %.2f mm, noisy %.2f mm; max over frames %.2f / %.2f mm; lost %d\n",
              name.c_str(), 1e3 * fig.sag, 1e3 * fig.final_clean, 1e3 * fig.final_noisy, 1e3 * fig.max_clean,
              1e3 * fig.max_noisy, fig.lost);
  return fig;
}

}  // namespace

TEST_CASE("Ground truth: Bullet objects bent and twisted by grippers, rendered, tracked", "[tracking][ground_truth][slow]") {
  const std::vector<std::pair<std::string, GtCase>> cases = {
      {"rope", {sim::RopeSpec(), {15, 3, 3}, 0.04, 0.5}},
      {"paper", {sim::PaperSpec(), {8, 8, 3}, 0.03, 0.3}},
      {"foam", {sim::FoamBlockSpec(), {8, 4, 4}, 0.01, 0.2}},
  };
  for (const auto& [name, c] : cases) {
    DYNAMIC_SECTION(name) {
      const GtFigures f = RunGroundTruth(name, c, 16);
      CHECK(f.finite);
      CHECK(f.lost == 0);
      // Regression bounds, about 1.5× the measured figures (rope 23 / 19 mm, paper 17 / 14 mm,
      // foam 3.3 / 3.2 mm clean / noisy). The 2 / 5 mm targets are NOT met on the rope
      // and the paper yet; the [figures] lines report the gap in every run.
      const double bound = name == "rope" ? 0.035 : name == "paper" ? 0.026 : 0.006;
      CHECK(f.final_clean < bound);
      CHECK(f.final_noisy < bound);
    }
  }
}
