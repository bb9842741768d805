#pragma once
// The ground-truth side of an episode: the Bullet world with its grippers, the OSMesa depth
// camera that renders it, and the true surface samples the metrics use. Only the bench sees
// this; controllers get the camera's cloud and the gripper poses (controller/api).
#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "softbench/bench/scenario.h"
#include "softbench/common/geometry.h"
#include "softbench/render/depth_camera.h"
#include "softbench/sim/world.h"

namespace sb::bench {

/// The engine spec of the scenario's object: kind defaults, then every explicit field.
/// Placement: the rest bounding-box centre goes to object.position, rotated by rpy about it.
sim::ObjectSpec MakeObjectSpec(const ObjectSpec& o, Vec3* centre_W);
/// Fills every "engine default" sentinel of the scenario with the value actually used, so the
/// resolved YAML states the real stiffness, size, placement and time step.
void ResolveEngineDefaults(Scenario* s);
/// Roll-pitch-yaw [rad] as R = Rz(y) Ry(p) Rx(r).
Mat3 Rpy(const Vec3d& rpy);
inline Vec3 V(const Vec3d& a) { return Vec3(a[0], a[1], a[2]); }

/// One rendered frame: the camera's result and the gripper poses at the same instant.
struct SceneFrame {
  render::CaptureResult capture;
  std::vector<Isometry3> X_WG;
  double ms_sim = 0, ms_render = 0;
  sim::StepResult step;
};

class Scene {
 public:
  explicit Scene(const Scenario& s);
  /// A fresh world at rest, grasped with the desired (false) or the initial-phase (true) points.
  void NewWorld(bool regrasp);
  /// Sets the gripper twists, advances one control period, renders.
  SceneFrame Step(const std::vector<Twist>& twists, std::uint64_t frame_index);

  std::vector<Isometry3> GripperPoses() const;
  /// Gripper origins of the grasp (W) for the desired (false) or initial-phase (true) points.
  std::vector<Vec3> GraspOrigins(bool regrasp) const;
  /// True positions of the rest-surface samples now (3×N) [m].
  Points Truth() const { return world_->Evaluate(samples_); }
  const Points& RestSamples() const { return p_u_; }
  const std::vector<sim::SurfaceSample>& Samples() const { return samples_; }
  const sim::SimWorld& World() const { return *world_; }
  const render::DepthCamera& Camera() const { return *camera_; }
  const CameraIntrinsics& Intrinsics() const { return K_; }
  const Isometry3& X_WC() const { return X_WC_; }
  double FrameDt() const { return frame_dt_; }

 private:
  const Scenario& s_;
  sim::ObjectSpec spec_;
  sim::WorldOptions wopt_;
  Vec3 centre_W_ = Vec3::Zero();
  std::unique_ptr<sim::SimWorld> world_;
  std::vector<sim::SurfaceSample> samples_;
  Points p_u_;
  std::optional<render::DepthCamera> camera_;
  CameraIntrinsics K_;
  Isometry3 X_WC_ = Isometry3::Identity();
  TriangleMesh gripper_box_, table_mesh_;
  double frame_dt_ = 1.0 / 30;
};

}  // namespace sb::bench
