// The controller registry: each controller once, with its description, its option list and
// its factory. Bullet-free (the parsers-only build compiles it; its factories are stubs there).
#include <fmt/format.h>

#include <stdexcept>

#include "controller_factories.h"
#include "softbench/bench/controllers.h"

namespace sb::bench {

const std::vector<ControllerEntry>& Controllers() {
  static const std::vector<ControllerEntry> k = {
      {"arap",
       "the paper's lattice ARAP tracking + shape servoing; options: the lattice, servo, tracking and planner keys",
       false, &NoOptionList, false, &MakeArapController},
      {"pose-replay",
       "oracle: drives each gripper back to its pose at the desired shape (what is reachable at all)", true,
       &PoseReplayOptionList, false, &MakePoseReplayController},
      {"adaptive",
       "model-free Jacobian of tracked features, Broyden rank-one updates online (Navarro-Alarcon et al.)", false,
       &AdaptiveOptionList, false, &MakeAdaptiveController},
      {"python", "a user's Python class (controller.script, controller.class; examples/python/)", false,
       &PythonOptionList, true, &MakePythonController},
  };
  return k;
}

const ControllerEntry& FindController(const std::string& name) {
  for (const auto& e : Controllers())
    if (e.name == name) return e;
  std::string known;
  for (const auto& e : Controllers()) known += (known.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument(fmt::format("controller.name = {}: unknown controller (known: {})", name, known));
}

std::vector<std::string> ControllerNames() {
  std::vector<std::string> n;
  for (const auto& e : Controllers()) n.push_back(e.name);
  return n;
}

}  // namespace sb::bench
