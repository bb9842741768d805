// The baseline controllers closed loop on the real tasks (ci settings), judged by the bench
// from the ground truth: pose-replay reaches every sheet and volume task; adaptive reaches
// T2.1 and T3.1 over three seeds. A controller that does nothing is the negative control.
#include <catch2/catch.hpp>

#include "episode_run.h"

using namespace sb;
using namespace sb::bench;

namespace {

// The ci suite's settings (assets/suites/ci.yaml).
std::vector<std::string> Ci(std::vector<std::string> extra) {
  std::vector<std::string> s = {"stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666",
                                "stop.threshold=0.005"};
  s.insert(s.end(), extra.begin(), extra.end());
  return s;
}

}  // namespace

// T2.4 changes the grasp points between the desired and the initial phase: the poses that made
// the desired shape hold other points of the sheet, so replaying them cannot reproduce it (below).
TEST_CASE("pose-replay converges on every T2.x / T3.x task with one grasp (ci settings)", "[slow][controller]") {
  for (const char* task : {"T2.1", "T2.2", "T2.3", "T2.5", "T2.6", "T3.1", "T3.2", "T3.3", "T3.4"}) {
    const nlohmann::json j = sb::bench::testing::RunShipped(task, Ci({"controller.name=pose-replay"}), "pose-replay");
    INFO(task << ": " << j.dump(2));
    CHECK(j["status"] == "converged");
    CHECK(j["privileged"] == true);
    CHECK(j["shape_rmse_m"]["final"].get<double>() < 0.005);
  }
}

TEST_CASE("pose-replay cannot reach T2.4's desired shape after the regrasp", "[slow][controller]") {
  // Measured (ci settings, seed 1): stalled, true RMSE ~46 -> ~101 mm: the old poses with the new
  // grasp points bend the sheet the wrong way.
  const nlohmann::json j = sb::bench::testing::RunShipped("T2.4", Ci({"controller.name=pose-replay"}), "pose-replay-24");
  INFO(j.dump(2));
  CHECK(j["status"] != "converged");
  CHECK(j["shape_rmse_m"]["final"].get<double>() > 0.02);
}

TEST_CASE("pose-replay with a vanishing gain does not converge (negative control)", "[slow][controller]") {
  const nlohmann::json j = sb::bench::testing::RunShipped(
      "T2.1", Ci({"controller.name=pose-replay", "controller.options.gain=1e-6", "stop.duration=3"}), "pose-replay-0");
  INFO(j.dump(2));
  CHECK(j["status"] != "converged");
}

TEST_CASE("adaptive reaches T2.1 and T3.1 over three seeds (ci settings)", "[slow][controller]") {
  // Every run passes the suites' gate rule (final <= 5 mm or >= 90 % reduction); at least 5 of
  // the 6 converge under the 5 mm / 1 s rule. Measured: all 6 converged with the capped CG
  // (2.9-4.7 mm); with the preconditioned solver T2.1 seed 3 stops on its own stall rule at
  // 5.1 mm true (feature RMSE 5.0 mm), 91 % reduced.
  int converged = 0;
  for (const char* task : {"T2.1", "T3.1"})
    for (int seed : {1, 2, 3}) {
      const nlohmann::json j = sb::bench::testing::RunShipped(
          task, Ci({"controller.name=adaptive", fmt::format("seed={}", seed)}), fmt::format("adaptive-{}", seed));
      INFO(task << " seed " << seed << ": " << j.dump(2));
      converged += j["status"] == "converged";
      const double fin = j["shape_rmse_m"]["final"].get<double>();
      CHECK((fin <= 0.005 || sb::bench::testing::Reduction(j) >= 0.9));
      CHECK(j["privileged"] == false);
    }
  CHECK(converged >= 5);
}
