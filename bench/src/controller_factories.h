#pragma once
// Factories of the registered controllers (bench/src/controller_catalogue.cpp): each builds
// its controller from a resolved scenario. Defined in controller_factories.cpp when the
// controllers are built in, as stubs that throw in the parsers-only build (episode_stub.cpp).
#include <memory>
#include <vector>

#include "softbench/controller/options.h"

namespace sb::ctrl {
class Controller;
}

namespace sb::bench {
struct Scenario;
std::unique_ptr<ctrl::Controller> MakeArapController(const Scenario& s);
/// Fills every null `tracking` key with the value the arap controller's tracker uses for this
/// object kind and these weights (tracking::TrackerOptionsFor), so the resolved scenario says
/// what runs. A no-op in the parsers-only build.
void ResolveTrackingDefaults(Scenario* s);
std::unique_ptr<ctrl::Controller> MakePythonController(const Scenario& s);
std::unique_ptr<ctrl::Controller> MakePoseReplayController(const Scenario& s);
std::unique_ptr<ctrl::Controller> MakeAdaptiveController(const Scenario& s);
// Their option lists (ControllerEntry::options).
std::vector<ctrl::OptionInfo> NoOptionList();
std::vector<ctrl::OptionInfo> PythonOptionList();
std::vector<ctrl::OptionInfo> PoseReplayOptionList();
std::vector<ctrl::OptionInfo> AdaptiveOptionList();
}  // namespace sb::bench
