#include "softbench/baselines/pose_replay.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "softbench/baselines/twist_tools.h"

namespace sb::ctrl {

namespace {

using O = PoseReplayOptions;
const std::vector<NumberField<O>>& Fields() {
  static const std::vector<NumberField<O>> f = {
      {"gain", &O::gain, "proportional gain on the pose error [1/s]", 1e-6, 100},
      {"ramp", &O::ramp, "the gain ramps up linearly over this time [s]", 0, 60},
      {"max_linear_speed", &O::max_linear_speed, "per-gripper linear speed cap [m/s]", 1e-6, 10},
      {"max_angular_speed", &O::max_angular_speed, "per-gripper angular speed cap [rad/s]", 1e-6, 100},
      {"pos_tol", &O::pos_tol, "done when every gripper is this close to its target [m]", 1e-9, 1},
      {"rot_tol", &O::rot_tol, "... and within this rotation of it [rad]", 1e-9, 3.2},
  };
  return f;
}

}  // namespace

std::vector<OptionInfo> PoseReplayOptionInfo() { return ListNumbers(Fields(), PoseReplayOptions{}); }

PoseReplayOptions ParsePoseReplayOptions(const std::map<std::string, std::string>& kv) {
  PoseReplayOptions o;
  ReadNumbers(OptionReader(kv, PoseReplayOptionInfo()), Fields(), &o);
  return o;
}

PoseReplayController::PoseReplayController(const PoseReplayOptions& options) : opt_(options) {
  CheckNumbers(Fields(), opt_);
}

void PoseReplayController::Begin(const EpisodeInfo& info) {
  if (info.allowed.size() != 6) throw std::invalid_argument("pose-replay: EpisodeInfo::allowed must have 6 entries");
  info_ = info;
  X_WG_.clear();
  targets_.clear();
}

void PoseReplayController::OnGrasp(const Grasp& grasp) { X_WG_ = grasp.X_WG; }

Report PoseReplayController::Observe(const Observation& frame) {
  X_WG_ = frame.X_WG;
  return {};
}

void PoseReplayController::OnDesiredShape() {
  if (static_cast<int>(X_WG_.size()) != info_.num_grippers)
    throw std::logic_error("pose-replay: no gripper poses observed before the desired shape");
  targets_ = X_WG_;
}

void PoseReplayController::OnServoStart() {}

Action PoseReplayController::Act(double time) {
  if (targets_.empty()) throw std::logic_error("pose-replay: Act before OnDesiredShape");
  if (X_WG_.size() != targets_.size()) throw std::logic_error("pose-replay: observed gripper count changed");
  const double k = opt_.gain * GainRamp(time, opt_.ramp);
  Action a;
  double err_m = 0, err_rad = 0;        // full errors (diagnostics)
  double masked_m = 0, masked_rad = 0;  // their allowed components (the stop rule)
  for (size_t g = 0; g < targets_.size(); ++g) {
    const Vec6 e = PoseDelta(X_WG_[g], targets_[g]);
    err_m = std::max(err_m, e.head<3>().norm());
    err_rad = std::max(err_rad, e.tail<3>().norm());
    const Twist masked = MaskTwist(Twist::FromVector(e), info_.allowed);
    masked_m = std::max(masked_m, masked.v.norm());
    masked_rad = std::max(masked_rad, masked.w.norm());
    a.twists.push_back(
        {ClampNorm(k * masked.v, opt_.max_linear_speed), ClampNorm(k * masked.w, opt_.max_angular_speed)});
  }
  a.diagnostics.Set("pose_err_m", err_m);
  a.diagnostics.Set("pose_err_rad", err_rad);
  if (masked_m <= opt_.pos_tol && masked_rad <= opt_.rot_tol) {
    a.done = true;
    char buf[160];
    std::snprintf(buf, sizeof(buf), "every gripper at its desired-shape pose (errors %.3f mm, %.4f rad", 1e3 * masked_m,
                  masked_rad);
    a.reason = buf;
    if (err_m > masked_m || err_rad > masked_rad) {
      std::snprintf(buf, sizeof(buf), "; the action mask leaves %.3f mm, %.4f rad", 1e3 * err_m, err_rad);
      a.reason += buf;
    }
    a.reason += ")";
    for (auto& t : a.twists) t = Twist{};
  }
  return a;
}

std::unique_ptr<Controller> MakePoseReplay(const PoseReplayOptions& options) {
  return std::make_unique<PoseReplayController>(options);
}

}  // namespace sb::ctrl
