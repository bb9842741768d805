// Acceptance regression: T1.2 (rope, partial servoing) seed 3 at the ci suite's
// settings. With one correspondence round per frame and the paper's ARAP weights (Γ 0.1,
// λ 1) the tracked rope slid along its axis (segment lengths 0.8-1.12 x rest while the Bullet
// rope stayed within 3 %), the servo chased the slip and the episode stalled at 46 mm true
// RMSE. The arap controller's defaults for linear objects (3 rounds, and the stiffer
// prior of tracking::LinearObjectFit(), Γ 1 λ 2) converge. The 1-round paper-weights run is
// the negative control: it shows this seed really exercises the failure, so the default's
// pass is not vacuous. Either fix alone also converges here (3 rounds + paper weights:
// 8.0 mm true; 1 round + Γ 1 λ 2: 4.6 mm true, tracking max 12.4 mm).
#include <catch2/catch.hpp>

#include "episode_run.h"

using namespace sb;
using namespace sb::bench;
using sb::bench::testing::Reduction;

namespace {

nlohmann::json RunT12Seed3(int rounds, const std::string& weights = "auto") {
  // The ci suite's overrides for T1.2 (assets/suites/ci.yaml), seed 3.
  return sb::bench::testing::RunShipped("T1.2",
                                        {"stop.duration=12", "object.surface_samples=600",
                                         "sim.dt=0.016666666666666666", "stop.threshold=0.005", "seed=3",
                                         "tracking.weights=" + weights,
                                         fmt::format("tracking.linear_correspondence_rounds={}", rounds)},
                                        fmt::format("r{}-{}", rounds, weights));
}

}  // namespace

TEST_CASE("T1.2 seed 3 (ci settings) converges with the linear-object correspondence rounds", "[slow][acceptance]") {
  const nlohmann::json j = RunT12Seed3(TrackingSpec{}.linear_correspondence_rounds);
  INFO(j.dump(2));
  CHECK(TrackingSpec{}.linear_correspondence_rounds == 3);
  CHECK(j["status"] == "converged");
  // The ci gate: final true shape RMSE <= 5 mm or >= 90 % reduction (measured at the ci
  // suite's 6 mm threshold: 3.8 mm, 97 %; at 8 mm 4.6 mm, 96 %; paper weights at 8 mm: 8.0 mm, 94 %).
  const double fin = j["shape_rmse_m"]["final"].get<double>();
  CHECK((fin <= 0.005 || Reduction(j) >= 0.9));
  // Slip bounded, below the negative control's > 15 mm: max 5.8 mm with the capped CG, 11.7 mm
  // with the preconditioned solver, whose rope swings without the capped solver's hidden damping
  // (1 round + paper weights: mean 6.6, max 24.5 mm).
  CHECK(j["tracking_rmse_m"]["max"].get<double>() < 0.015);
}

TEST_CASE("T1.2 seed 3 (ci settings) with one round and the paper's weights slips (negative control)", "[slow][acceptance]") {
  const nlohmann::json j = RunT12Seed3(1, "paper");
  INFO(j.dump(2));
  // Measured: not converged (the 360-step cap; the stall window waits for the end of the gain
  // ramp), 129.5 -> 7.8 mm true RMSE, tracking max 25.4 mm: the slipped lattice leaves the true
  // shape above the 5 mm threshold.
  CHECK(j["status"] != "converged");
  CHECK(j["shape_rmse_m"]["final"].get<double>() > 0.005);
  CHECK(j["tracking_rmse_m"]["max"].get<double>() > 0.015);
}

TEST_CASE("tracking.linear_correspondence_rounds < 1 is rejected naming the key", "[acceptance]") {
  const std::string file = std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T1.2.yaml";
  CHECK(LoadScenario(file, {ParseOverride("tracking.linear_correspondence_rounds=1")}).tracking.linear_correspondence_rounds == 1);
  CHECK_THROWS_WITH(LoadScenario(file, {ParseOverride("tracking.linear_correspondence_rounds=0")}),
                    Catch::Contains("tracking.linear_correspondence_rounds = 0"));
}

TEST_CASE("scenario tracking.weights: default auto, round-trips, bad value names key and value", "[bench][scenario]") {
  const std::string file = std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T1.2.yaml";
  const Scenario s = LoadScenario(file);
  CHECK(s.tracking.weights == "auto");
  for (const char* w : {"paper", "camera", "linear", "auto"}) {
    const Scenario o = LoadScenario(file, {ParseOverride(std::string("tracking.weights=") + w)});
    CHECK(o.tracking.weights == w);
    CHECK(ToYaml(o).find(std::string("weights: ") + w) != std::string::npos);
    CHECK(ParseScenario(ToYaml(o), "resolved") == o);
  }
  // Negative control: a different value is a different scenario (the comparison sees the field).
  CHECK_FALSE(LoadScenario(file, {ParseOverride("tracking.weights=paper")}) == s);
  try {
    LoadScenario(file, {ParseOverride("tracking.weights=stiff")});
    FAIL("no exception for tracking.weights=stiff");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("tracking.weights = stiff"));
    CHECK_THAT(e.what(), Catch::Contains("auto, paper, camera, linear"));
  }
  try {
    LoadScenario(file, {ParseOverride("tracking.wieghts=paper")});
    FAIL("no exception for tracking.wieghts");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("tracking.wieghts"));
  }
}
