#pragma once
// Factories of the registered controllers (bench/src/controller_catalogue.cpp): each builds
// its controller from a resolved scenario. Defined in controller_factories.cpp when the
// controllers are built in, as stubs that throw in the parsers-only build (episode_stub.cpp).
#include <memory>

namespace sb::ctrl {
class Controller;
}

namespace sb::bench {
struct Scenario;
std::unique_ptr<ctrl::Controller> MakeArapController(const Scenario& s);
std::unique_ptr<ctrl::Controller> MakePythonController(const Scenario& s);
}  // namespace sb::bench
