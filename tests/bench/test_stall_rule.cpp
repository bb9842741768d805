// The arap controller's no-progress ("stall") rule in closed loop at the paper's gain: the
// window opens after the gain ramp and lasts max(stop.stall_window, stop.stall_time_constants
// / k_p) (servo::ServoOptions::StallWindow), so T2.1 under the paper's protocol (its Jacobian,
// k_p = 0.1/s, 2 s ramp) is not stopped while the gain rises (a 3 s window from the first
// step stopped it at 3 s). Negative control: with no motion possible and a 1 s window the rule
// fires right after the ramp.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "episode_run.h"

namespace {

// The ci suite's fidelity (assets/suites/ci.yaml), T2.1 at the paper's k_p for full servoing.
std::vector<std::string> Paper(std::vector<std::string> extra) {
  std::vector<std::string> s = {"object.surface_samples=600", "sim.dt=0.016666666666666666", "servo.gain=0.1",
                                "servo.ramp=2", "stop.duration=6"};
  s.insert(s.end(), extra.begin(), extra.end());
  return s;
}

}  // namespace

TEST_CASE("T2.1 at k_p 0.1: the stall rule does not fire during the gain ramp", "[slow][acceptance]") {
  const nlohmann::json j = sb::bench::testing::RunShipped("T2.1", Paper({"servo.jacobian=paper"}), "ramp");
  INFO(j.dump(2));
  // The episode runs to its 6 s cap: the controller never declared "no progress".
  CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("servo-phase cap reached"));
  CHECK(j["servo_seconds"].get<double>() > 5.9);
}

TEST_CASE("T2.1 at k_p 0.1: the stall rule fires when progress genuinely stops", "[slow][acceptance]") {
  // Grippers limited to 1 µm/s: the shape cannot change. Window max(1 s, 0.1 / k_p) = 1 s.
  const nlohmann::json j = sb::bench::testing::RunShipped(
      "T2.1",
      Paper({"servo.jacobian=exact", "servo.max_linear_speed=1e-6", "servo.max_angular_speed=1e-6",
             "stop.stall_window=1", "stop.stall_time_constants=0.1"}),
      "frozen");
  INFO(j.dump(2));
  CHECK(j["status"] == "stalled");
  CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("no progress"));
  // Fired one window after the ramp (2 s + 1 s), then the bench's 1 s hold: well before the cap.
  CHECK(j["servo_seconds"].get<double>() < 4.5);
  CHECK(j["servo_seconds"].get<double>() > 3.9);
}
