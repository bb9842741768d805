// The factories of the registered controllers: scenario keys → each controller's options.
#include "controller_factories.h"

#include <stdexcept>

#include "softbench/arap/arap_controller.h"
#include "softbench/baselines/adaptive.h"
#include "softbench/baselines/pose_replay.h"
#include "softbench/bench/scenario.h"
#include "sim_jacobian.h"
#ifdef SOFTBENCH_HAVE_PYTHON
#include "softbench/python/embed.h"
#endif

namespace sb::bench {

std::unique_ptr<ctrl::Controller> MakeArapController(const Scenario& s) {
  arap::ArapOptions o;
  o.lattice.nodes = s.lattice.nodes;
  o.lattice.margin = s.lattice.margin;
  o.lattice.weights = s.lattice.weights == "cotangent" ? lattice::EdgeWeights::kCotangent : lattice::EdgeWeights::kUniform;
  o.lattice.prune_empty_cells = s.lattice.prune_empty_cells;
  o.weights = s.tracking.weights;
  o.linear_correspondence_rounds = s.tracking.linear_correspondence_rounds;
  const auto& r = s.servo.region;
  o.region = {r.kind, r.axis, r.of, r.sections, r.nodes, r.half_axis, r.half_side};
  auto& so = o.servo;
  so.jacobian = s.servo.jacobian;
  so.control.gain = s.servo.gain;
  so.control.ramp_time = s.servo.ramp;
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
