#pragma once
/// A scripted tracking episode on synthetic data: a fixture is deformed by a ramped
/// bend/twist while it moves rigidly, rendered by the synthetic camera, and tracked; the
/// error is p^c against the true positions of the same rest points.
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "lattice_floor.h"
#include "object_fixtures.h"
#include "softbench/tracking/tracker.h"
#include "synthetic_scene.h"

namespace sb::testing {

struct ScriptOptions {
  double bend = 0.0, twist = 0.0;   ///< final deformation (BendTwist units)
  int ramp_frames = 40;             ///< frames to ramp the deformation
  int hold_frames = 10;             ///< frames at the final shape
  Vec3 drift_per_frame = Vec3::Zero();   ///< rigid translation per frame [m]
  double spin_per_frame = 0.0;           ///< rigid rotation per frame about the camera-facing axis [rad]
  SensorNoise noise;
  uint32_t seed = 1;
  Isometry3 start_error = Isometry3::Identity();  ///< tracker starts at start_error · true pose
  /// A 3 cm gripper-like box over the +x end (at the +x gripper, 2.5 cm towards the camera):
  /// it occludes the object and its own points enter the cloud.
  bool occluder = false;
  /// Two grippers hold the object 2 cm from its x ends (paper §IV-D: their 8 nearest lattice
  /// nodes become known nodes, posed by the true local frame of the deformed object there).
  bool grippers = false;
  tracking::TrackerOptions tracker;
};

struct ScriptResult {
  std::vector<double> rms;          ///< per frame [m]
  std::vector<tracking::TrackStatus> status;
  std::vector<double> ms;           ///< per-frame tracking time [ms]
  std::vector<double> icp_rmse;     ///< per frame: the step-3 ICP RMS [m] (0 when ICP did not run)
  std::vector<int> recovery_passes; ///< per frame: TrackResult::recovery_passes
  std::vector<double> recovery_motion; ///< per frame: TrackResult::recovery_motion
  std::vector<double> uncovered;    ///< per frame: TrackResult::icp_uncovered
  double final_rms = 0.0;
  double final_floor = 0.0;         ///< representation floor of the last frame (lattice_floor.h) [m]
  int lost_frames = 0;
  bool finite = true;
  std::string last_report;
};

/// The object's pose at frame k: yawed 20° in W, drifting.
inline Isometry3 ObjectPose(const ScriptOptions& o, int k) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(20.0 * M_PI / 180 + k * o.spin_per_frame, Vec3::UnitZ()).toRotationMatrix();
  X.translation() = k * o.drift_per_frame;
  return X;
}

/// The true pose of a gripper holding the object at rest-frame x-coordinate x at frame k:
/// origin on the deformed x axis, orientation the polar factor of the map's Jacobian.
inline Isometry3 GripperPoseAt(const ScriptOptions& o, int k, double x) {
  const double a = std::min(1.0, static_cast<double>(k) / std::max(1, o.ramp_frames));
  const BendTwist phi{a * o.bend, a * o.twist};
  const double h = 1e-4;
  Mat3 J;
  for (int c = 0; c < 3; ++c) {
    Vec3 d = Vec3::Zero();
    d(c) = h;
    J.col(c) = (phi.Apply(Vec3(Vec3(x, 0, 0) + d)) - phi.Apply(Vec3(Vec3(x, 0, 0) - d))) / (2 * h);
  }
  const Eigen::JacobiSVD<Mat3> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Isometry3 X = ObjectPose(o, k);
  Isometry3 G = Isometry3::Identity();
  G.linear() = X.linear() * svd.matrixU() * svd.matrixV().transpose();
  G.translation() = X * phi.Apply(Vec3(x, 0, 0));
  return G;
}

inline ScriptResult RunScript(const ObjectFixture& f, const ScriptOptions& o,
                              const std::function<void(int, tracking::Tracker&)>& per_frame = {}) {
  const lattice::LatticeModel model = lattice::LatticeModel::Build(f.p_u, DefaultOptions(f));
  const Points dense = DenseSurface(f.name);
  const SyntheticCamera cam = DefaultCamera();
  tracking::TrackerOptions to = o.tracker;
  tracking::Tracker tracker(model, to, o.start_error * ObjectPose(o, 0));
  tracking::CameraView view{cam.K(), cam.X_WC()};
  ScriptResult res;
  const int frames = o.ramp_frames + o.hold_frames;
  Occluder occ;
  Points occ_pts;
  for (int k = 0; k <= frames; ++k) {
    const double a = std::min(1.0, static_cast<double>(k) / std::max(1, o.ramp_frames));
    const BendTwist phi{a * o.bend, a * o.twist};
    const Isometry3 X = ObjectPose(o, k);
    const Points dense_W = X * phi.Apply(dense);
    const Points truth = X * phi.Apply(f.p_u);
    std::vector<const Points*> surfaces = {&dense_W};
    if (o.occluder) {
      const Vec3 end = X * phi.Apply(Vec3(f.p_u.row(0).maxCoeff() - 0.02, 0, 0));
      const Vec3 towards = (cam.Centre() - end).normalized() * 0.025;
      occ.min = end + towards - Vec3::Constant(0.015);
      occ.max = end + towards + Vec3::Constant(0.015);
      occ_pts = occ.Samples();
      surfaces.push_back(&occ_pts);
    }
    const PointCloud cloud = cam.Render(surfaces, o.noise, o.seed * 7919u + k);
    if (per_frame) per_frame(k, tracker);
    std::vector<tracking::GripperPose> grips;
    if (o.grippers) {
      const double xe = f.p_u.row(0).maxCoeff() - 0.02;
      for (int g = 0; g < 2; ++g) {
        const Isometry3 X_WG = GripperPoseAt(o, k, g == 0 ? -xe : xe);
        if (k == 0) tracker.SetKnownNodes(g, tracker.NearestNodes(X_WG.translation(), 8), X_WG);
        grips.push_back({g, X_WG});
      }
    }
    const tracking::TrackResult r = tracker.Track(cloud, cam.Centre(), grips, &view);
    res.status.push_back(r.status);
    res.ms.push_back(r.ms.total);
    res.icp_rmse.push_back(r.icp_rmse);
    res.recovery_passes.push_back(r.recovery_passes);
    res.recovery_motion.push_back(r.recovery_motion);
    res.uncovered.push_back(r.icp_uncovered);
    res.lost_frames += r.status == tracking::TrackStatus::kTrackingLost || r.status == tracking::TrackStatus::kSolveFailed;
    res.finite = res.finite && tracker.LatticeShape().allFinite();
    res.rms.push_back(Rms(tracker.ObjectShape(), truth));
    if (k == frames) res.final_floor = RepresentationFloor(model, truth);
    res.last_report = r.Report();
  }
  res.final_rms = res.rms.back();
  return res;
}

/// Paper-default-ish deformation per object type.
inline ScriptOptions DefaultScript(const std::string& name) {
  ScriptOptions o;
  if (name == "rope") o.bend = 2.0, o.twist = 1.0;        // 80° bend, 40° twist end to end
  else if (name == "sheet") o.bend = 3.0, o.twist = 1.5;  // 51° bend, 25° twist
  else o.bend = 2.0, o.twist = 2.0;                       // 23° bend, 23° twist
  o.drift_per_frame = Vec3(0.0005, 0.0003, 0.0);
  o.spin_per_frame = 0.002;
  o.tracker.fit = tracking::LatticeFitOptions::CameraTuned();  // Γ = 1, λ = 0.5 (lattice_fit.h)
  return o;
}

}  // namespace sb::testing
