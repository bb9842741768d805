// Regression: T3.2 (shoe sole rolled ~150 deg about its long axis, the
// visible side changes) needs the scenario's one intermediate planner target. Servoed straight
// to s* the linearised control law answers the 150 deg error mostly with yaw and pitch, the sole
// twists edge-on and the tracker loses it for seconds (5-9 cm tracking RMSE). What follows is
// chaotic: at full length seed 1 stalled (40 mm and 73 mm true RMSE with two builds of the same
// day) or recovered and converged (a third); at the ci settings it recovered. So the planner-off
// negative control asserts the robust symptom, the tracking loss, not the status.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "episode_run.h"

using namespace sb;
using namespace sb::bench;
using sb::bench::testing::Reduction;

namespace {

std::string T32() { return std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T3.2.yaml"; }

nlohmann::json Run(const std::vector<std::string>& sets, const std::string& tag) {
  return sb::bench::testing::RunShipped("T3.2", sets, tag);
}

}  // namespace

TEST_CASE("T3.2 ships one intermediate target inside its initial path", "[acceptance]") {
  const Scenario s = LoadScenario(T32());
  CHECK(s.planner.mode == "targets");
  REQUIRE(s.planner.targets.size() == 1);
  double len = 0;
  for (const auto& seg : s.initial_path.segments) len += seg.duration;
  CHECK(s.planner.targets[0] > 0.0);
  CHECK(s.planner.targets[0] < len);
}

TEST_CASE("T3.2 seed 1 (ci settings) converges through the intermediate target", "[slow][acceptance]") {
  // The ci suite's overrides (assets/suites/ci.yaml), seed 1.
  const nlohmann::json j = Run({"stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666",
                                "stop.threshold=0.0035", "seed=1"},
                               "ci");
  INFO(j.dump(2));
  CHECK(j["status"] == "converged");
  // The suite gate (measured 70.3 -> 2.1 mm, 6.9 s of servo).
  const double fin = j["shape_rmse_m"]["final"].get<double>();
  CHECK((fin <= 0.005 || Reduction(j) >= 0.9));
  // The sole stays tracked through the flip: measured max 7.5 mm (planner off: 55-85 mm).
  CHECK(j["tracking_rmse_m"]["max"].get<double>() < 0.02);
}

TEST_CASE("T3.2 seed 1 (ci settings) without the planner loses the sole (negative control)", "[slow][acceptance]") {
  const nlohmann::json j = Run({"stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666",
                                "stop.threshold=0.0035", "seed=1", "planner.mode=none", "planner.targets=[]"},
                               "off");
  INFO(j.dump(2));
  // Measured: tracking max 77 mm at the ci settings (full length: 55-85 mm), with the planner 7.5 mm.
  CHECK(j["tracking_rmse_m"]["max"].get<double>() > 0.03);
}
