// The factories of the registered controllers: scenario keys → each controller's options.
#include "controller_factories.h"

#include <stdexcept>

#include "softbench/arap/arap_controller.h"
#include "softbench/baselines/adaptive.h"
#include "softbench/baselines/pose_replay.h"
#include "softbench/tracking/tracker.h"
#include "softbench/bench/scenario.h"
#include "sim_jacobian.h"
#ifdef SOFTBENCH_HAVE_PYTHON
#include "softbench/python/embed.h"
#endif

namespace sb::bench {

namespace {
// The scenario's tracking keys and the tracker's overrides, paired once: f(key, option).
template <class F>
void EachTrackingKey(TrackingSpec& t, tracking::TrackerOverrides& v, F f) {
  f(t.correspondence_rounds, v.correspondence_rounds);
  f(t.crop_margin, v.crop_margin);
  f(t.icp.with_known_nodes, v.icp_with_known_nodes);
  f(t.fit.gamma_matched, v.gamma_matched);
  f(t.fit.gamma_other, v.gamma_other);
  f(t.fit.data_weight, v.data_weight);
  f(t.fit.max_iterations, v.fit_max_iterations);
  f(t.fit.tolerance, v.fit_tolerance);
  f(t.fit.energy_tolerance, v.fit_energy_tolerance);
  f(t.fit.anderson_depth, v.fit_anderson_depth);
  f(t.icp.metric, v.icp_metric);
  f(t.icp.point_weight, v.icp_point_weight);
  f(t.icp.max_iterations, v.icp_max_iterations);
  f(t.icp.tolerance, v.icp_tolerance);
  f(t.correspondences.two_way, v.two_way);
  f(t.correspondences.max_distance, v.match_distance);
  f(t.recovery.enabled, v.recovery);
  f(t.recovery.max_frames, v.recovery_max_frames);
  f(t.recovery.min_frames, v.recovery_min_frames);
  f(t.recovery.max_passes, v.recovery_max_passes);
  f(t.recovery.icp_iterations, v.recovery_icp_iterations);
  f(t.recovery.icp_point_weight, v.recovery_icp_point_weight);
  f(t.recovery.rigid_only, v.recovery_rigid_only);
  f(t.recovery.crop_margin, v.recovery_crop_margin);
  f(t.recovery.fit_margin, v.recovery_fit_margin);
  f(t.recovery.min_motion, v.recovery_min_motion);
  f(t.recovery.settle_motion, v.recovery_settle_motion);
}

tracking::TrackerOverrides Overrides(TrackingSpec t) {
  tracking::TrackerOverrides v;
  EachTrackingKey(t, v, [](const auto& key, auto& option) { option = key; });
  return v;
}
}  // namespace

void ResolveTrackingDefaults(Scenario* s) {
  TrackingSpec& t = s->tracking;
  const tracking::TrackerOptions to =
      tracking::TrackerOptionsFor(s->object.kind, t.weights, t.linear_correspondence_rounds, Overrides(t));
  to.Validate("tracking");  // a combination the per-key ranges cannot catch (e.g. min_frames > max_frames)
  tracking::TrackerOverrides v = tracking::TrackerOverrides::From(to);
  EachTrackingKey(t, v, [](auto& key, const auto& option) { key = option; });
}

std::unique_ptr<ctrl::Controller> MakeArapController(const Scenario& s) {
  arap::ArapOptions o;
  o.lattice.nodes = s.lattice.nodes;
  o.lattice.margin = s.lattice.margin;
  o.lattice.weights = s.lattice.weights == "cotangent" ? lattice::EdgeWeights::kCotangent : lattice::EdgeWeights::kUniform;
  o.lattice.prune_empty_cells = s.lattice.prune_empty_cells;
  o.weights = s.tracking.weights;
  o.linear_correspondence_rounds = s.tracking.linear_correspondence_rounds;
  o.tracker_overrides = Overrides(s.tracking);
  const auto& r = s.servo.region;
  o.region = {r.kind, r.axis, r.of, r.sections, r.nodes, r.half_axis, r.half_side};
  auto& so = o.servo;
  so.jacobian = s.servo.jacobian;
  so.control.gain = s.servo.gain;
  so.control.ramp_time = s.servo.ramp;
  so.control.axis_gains = s.servo.axis_gains;
  so.control.damping = s.servo.damping;
  so.control.max_linear_speed = s.servo.max_linear_speed;
  so.control.max_angular_speed = s.servo.max_angular_speed;
  so.control.mask = servo::ActionMaskFromString(s.servo.action_mask);
  so.converged_rmse = s.stop.threshold;
  so.stall_window = s.stop.stall_window;
  so.stall_time_constants = s.stop.stall_time_constants;
  so.stall_min_progress = s.stop.stall_ratio;
  so.jacobian_every = std::max(1, s.servo.jacobian_every);
  so.jacobian_options = ControlLoopJacobianOptions();  // numeric: ARAP-SS style, see sim_jacobian.h
  o.probe_jacobians = s.servo.probe_jacobians;
  o.planner = s.planner.mode;
  o.planner_targets = s.planner.targets;
  o.planner_switch_rmse = s.planner.switch_threshold;
  return std::make_unique<arap::ArapController>(std::move(o));
}

std::unique_ptr<ctrl::Controller> MakePoseReplayController(const Scenario& s) {
  return ctrl::MakePoseReplay(ctrl::ParsePoseReplayOptions(s.controller.options));
}

std::unique_ptr<ctrl::Controller> MakeAdaptiveController(const Scenario& s) {
  return ctrl::MakeAdaptive(ctrl::ParseAdaptiveOptions(s.controller.options));
}

std::vector<ctrl::OptionInfo> NoOptionList() { return {}; }
std::vector<ctrl::OptionInfo> PoseReplayOptionList() { return ctrl::PoseReplayOptionInfo(); }
std::vector<ctrl::OptionInfo> AdaptiveOptionList() { return ctrl::AdaptiveOptionInfo(); }
std::vector<ctrl::OptionInfo> PythonOptionList() {
  return {{"timeout_s", "5", "wall-time limit of one call into Python [s]", 0.001, 3600}};
}

std::unique_ptr<ctrl::Controller> MakePythonController(const Scenario& s) {
#ifdef SOFTBENCH_HAVE_PYTHON
  return python::MakePythonController(s);
#else
  (void)s;
  throw std::invalid_argument("this softbench was built without Python support (pybind11 not found)");
#endif
}

}  // namespace sb::bench
