#pragma once
/// `pose-replay`: the privileged oracle. It records the gripper poses that made the desired
/// shape (at OnDesiredShape, from the last observation) and in the servo phase drives each
/// gripper back to its recorded pose. A real robot given only the desired cloud does not
/// know these poses, hence "privileged"; on an elastic object without hysteresis it shows
/// what returning the grippers achieves (the floor a shape servo is compared against).
///
/// Law, per gripper g, world frame W:
///   v_g = k(t) (p*_g − p_g),     ω_g = k(t) log(R*_g R_gᵀ)   (rotation vector in W),
///   k(t) = gain · GainRamp(t, ramp);  forbidden components (EpisodeInfo::allowed) are zeroed
///   first, then |v_g| <= max_linear_speed and |ω_g| <= max_angular_speed (each scaled
///   separately, direction kept). IntegrateTwist of this twist moves the gripper along the
///   geodesic to the target, so the error decays exponentially once the speed caps no longer bind.
/// Done when every gripper's error, restricted to the allowed components, is within pos_tol
/// [m] and rot_tol [rad]: components the action mask forbids cannot be corrected, so they
/// do not keep the controller running. The diagnostics `pose_err_m` / `pose_err_rad` are the
/// full (unmasked) largest errors over the grippers.
///
/// Regrasp tasks: the target stays the desired-phase pose. After a regrasp the grippers
/// hold the object at other points, so those poses are in general not the ones that make
/// the desired shape (and may stretch or crush it); the oracle is then not an upper bound.
///
/// Report::estimate stays NaN: a pose error is not a shape error.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "softbench/baselines/options.h"
#include "softbench/controller/controller.h"

namespace sb::ctrl {

struct PoseReplayOptions {
  double gain = 1.0;               ///< proportional gain k [1/s], > 0
  double ramp = 0.5;               ///< k ramps linearly from 0 over this time [s]; 0 = no ramp
  double max_linear_speed = 0.05;  ///< |v| cap per gripper [m/s], > 0
  double max_angular_speed = 0.5;  ///< |ω| cap per gripper [rad/s], > 0
  double pos_tol = 1e-4;           ///< done when every position error is below this [m]
  double rot_tol = 1e-3;           ///< ... and every rotation error below this [rad]
  bool operator==(const PoseReplayOptions&) const = default;
};

/// The options as the bench's registry lists them (key, default text, help, range).
std::vector<OptionInfo> PoseReplayOptionInfo();
/// Defaults overridden by the given keys (the constructor checks the same ranges); throws std::invalid_argument
/// "controller.options.<key> = <value>: <expected>" for an unknown key or a bad value.
PoseReplayOptions ParsePoseReplayOptions(const std::map<std::string, std::string>& kv);

class PoseReplayController final : public Controller {
 public:
  explicit PoseReplayController(const PoseReplayOptions& options = {});

  void Begin(const EpisodeInfo& info) override;
  void OnGrasp(const Grasp& grasp) override;
  Report Observe(const Observation& frame) override;
  /// Records the last observation's gripper poses as the targets. Throws std::logic_error
  /// if no frame with num_grippers poses was observed.
  void OnDesiredShape() override;
  void OnServoStart() override;
  /// Throws std::logic_error before OnDesiredShape.
  Action Act(double time) override;

  const std::vector<Isometry3>& Targets() const { return targets_; }

 private:
  PoseReplayOptions opt_;
  EpisodeInfo info_;
  std::vector<Isometry3> X_WG_;     // the last observation's poses
  std::vector<Isometry3> targets_;  // recorded at OnDesiredShape
};

std::unique_ptr<Controller> MakePoseReplay(const PoseReplayOptions& options);

}  // namespace sb::ctrl
