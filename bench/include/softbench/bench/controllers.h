#pragma once
/// The controller registry: every controller the bench can run, by name, registered once
/// (bench/src/controller_catalogue.cpp). The scenario parser, `softbench list` and the
/// episode runner read it. Bullet-free: this header and its catalogue compile into the
/// parsers-only build too (the factories are stubbed there).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "softbench/controller/options.h"

namespace sb::ctrl {
class Controller;
}

namespace sb::bench {

struct Scenario;

/// One option a controller accepts under `controller.options` (controller/api options.h).
using ControllerOption = ctrl::OptionInfo;

struct ControllerEntry {
  std::string name;
  std::string description;    ///< one line (softbench list)
  /// Uses information a real robot would not have (e.g. the gripper poses that made the
  /// desired shape); recorded as summary.json "privileged".
  bool privileged = false;
  /// Its options (defaults and ranges); empty in the parsers-only build.
  std::vector<ControllerOption> (*options)() = nullptr;
  /// Accepts any option key (passed through, e.g. to a Python class).
  bool open_options = false;
  /// Builds the controller for a resolved scenario; throws std::invalid_argument for a bad
  /// configuration. Null in the parsers-only build.
  std::unique_ptr<ctrl::Controller> (*make)(const Scenario&) = nullptr;
};

/// Every registered controller, in `softbench list` order.
const std::vector<ControllerEntry>& Controllers();
/// The entry of `name`; throws std::invalid_argument naming the known ones.
const ControllerEntry& FindController(const std::string& name);
/// Names only (for OneOf checks).
std::vector<std::string> ControllerNames();

}  // namespace sb::bench
