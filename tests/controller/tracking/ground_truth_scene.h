#pragma once
/// The engine ground-truth scene shared by test_tracking_ground_truth.cpp and
/// test_tracking_floor.cpp: a Bullet object (engine/sim) held by two grippers 2 cm from its
/// x ends, sagging under gravity, then bent/twisted by them one 0.1 s quasi-static command
/// per frame; rendered by the OSMesa depth camera (engine/render) at ~0.6 m, noise-free and
/// with the D435 noise model. Truth = the simulator's positions of 1000 fixed surface samples
/// (the same faces the camera renders). Tests may link the engine; the tracker never does.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "softbench/render/depth_camera.h"
#include "softbench/render/primitives.h"
#include "softbench/sim/world.h"
#include "softbench/tracking/tracker.h"

namespace sb::testing {

struct GtCase {
  sim::ObjectSpec spec;
  std::array<int, 3> nodes;  ///< the default lattice for the object type
  double approach_speed;     ///< each gripper towards the centre [m/s]
  double lift_speed;         ///< +x gripper upwards [m/s]
  double twist_rate;         ///< +x gripper about the object x axis [rad/s]
};

/// Rope and paper: one end lifted and twisted (a smooth bend; pushing the ends together
/// instead buckles a slender body, whose mid-span then jumps by centimetres per frame —
/// the square-root onset of buckling — far beyond frame-to-frame matching).
inline std::vector<std::pair<std::string, GtCase>> GroundTruthCases() {
  return {
      {"rope", {sim::RopeSpec(), {15, 3, 3}, 0.0, 0.05, 0.5}},
      {"paper", {sim::PaperSpec(), {8, 8, 3}, 0.0, 0.04, 0.3}},
      {"foam", {sim::FoamBlockSpec(), {8, 4, 4}, 0.01, 0.0, 0.2}},
  };
}

class GtScene {
 public:
  explicit GtScene(const GtCase& c) : c_(c), world_(c.spec, sim::WorldOptions{}) {
    const double L = c.spec.size.x();
    for (int g = 0; g < 2; ++g) {
      sim::GripperSpec gs;
      gs.name = g == 0 ? "left" : "right";
      gs.X_WG.translation() = Vec3((g == 0 ? -1 : 1) * (L / 2 - 0.02), 0, c.spec.size.z() / 2);
      gs.grasp.radius = 0.015;
      world_.AddGripper(gs);
    }
    sim::SurfaceSampleOptions so;
    so.count = 1000;
    so.seed = 7;
    samples_ = world_.SampleRestSurface(so);
    p_u_ = world_.Evaluate(samples_);  // rest surface, before any step
    render::DepthCameraConfig cc_clean, cc_noisy;
    cc_clean.noise = render::NoiseOptions::Off();
    cc_noisy.noise = render::NoiseOptions::ForStream(cc_noisy.K);
    cc_clean.keep_ids = cc_noisy.keep_ids = {1};  // segmented object pixels, as in the paper's setup
    cc_noisy.seed = 3;
    cam_clean_ = std::make_unique<render::DepthCamera>(cc_clean);
    cam_noisy_ = std::make_unique<render::DepthCamera>(cc_noisy);
    view_ = tracking::CameraView{cc_clean.K, X_WC_};
  }

  const Points& RestPoints() const { return p_u_; }  ///< p^u (before the sag), 3×1000 [m], W
  /// Gripper poses now (before Settle: the grasp poses).
  std::vector<tracking::GripperPose> Grippers() const {
    return {{0, world_.GripperPose(0)}, {1, world_.GripperPose(1)}};
  }
  /// Frame k: k = 0 settles under gravity between the grippers; k > 0 one 0.1 s command.
  void Advance(int k) {
    if (k == 0) {
      REQUIRE(world_.Settle().ok());
      return;
    }
    std::vector<Twist> V(2);
    V[0].v = Vec3(c_.approach_speed, 0, 0);
    V[1].v = Vec3(-c_.approach_speed, 0, c_.lift_speed);
    V[1].w = Vec3(c_.twist_rate, 0, 0);
    const sim::StepResult sr = world_.Command(V, 0.1);
    REQUIRE(sr.status != sim::SimStatus::kDiverged);
  }
  Points Truth() const { return world_.Evaluate(samples_); }
  /// Renders frame k (object id 1, grippers 10/11) with both cameras.
  void Capture(int k) {
    const TriangleMesh surf = world_.SurfaceMesh();
    std::vector<render::MeshInstance> scene = {{&surf, Isometry3::Identity(), 1}};
    for (int g = 0; g < 2; ++g) scene.push_back({&gripper_box_, world_.GripperPose(g), static_cast<std::uint16_t>(10 + g)});
    REQUIRE(cam_clean_->Capture(X_WC_, scene, k).status == render::RenderStatus::kOk);
    REQUIRE(cam_noisy_->Capture(X_WC_, scene, k).status == render::RenderStatus::kOk);
  }
  const PointCloud& Cloud(bool noisy) const { return noisy ? cam_noisy_->cloud() : cam_clean_->cloud(); }
  const Isometry3& X_WC() const { return X_WC_; }
  const tracking::CameraView& View() const { return view_; }

  /// Indices of the samples the noise-free camera saw in the last Capture: the sample's
  /// depth matches the rendered object depth at its pixel within `tol` [m] (the rope's far
  /// side is 1 cm behind; the 1 mm paper counts as seen from both faces, like the tracker's
  /// two-sided points).
  std::vector<int> VisibleSamples(const Points& truth, double tol = 0.002) const {
    const render::DepthImage& d = cam_clean_->clean_depth();
    const CameraIntrinsics& K = view_.K;
    const Isometry3 X_CW = X_WC_.inverse();
    std::vector<int> vis;
    for (int j = 0; j < truth.cols(); ++j) {
      const Vec3 p_C = X_CW * Vec3(truth.col(j));
      if (!(p_C.z() > K.near)) continue;
      const Eigen::Vector2d uv = K.Project(p_C);
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= d.width || v >= d.height) continue;
      const std::size_t at = static_cast<std::size_t>(v) * d.width + u;
      if (d.z[at] > 0 && (!d.HasIds() || d.id[at] == 1) && std::abs(d.z[at] - p_C.z()) < tol) vis.push_back(j);
    }
    return vis;
  }

 private:
  GtCase c_;
  sim::SimWorld world_;
  std::vector<sim::SurfaceSample> samples_;
  Points p_u_;
  std::unique_ptr<render::DepthCamera> cam_clean_, cam_noisy_;
  const Isometry3 X_WC_ = LookAt(Vec3(0.0, -0.25, 0.56), Vec3(0, 0, 0.02), Vec3::UnitY());  // ~0.6 m
  tracking::CameraView view_;
  const TriangleMesh gripper_box_ = render::MakeBox(Vec3(0.02, 0.02, 0.02));
};

}  // namespace sb::testing
