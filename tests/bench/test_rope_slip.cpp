// Issue 6 acceptance regression: T1.2 (rope, partial servoing) seed 3 at the ci suite's
// settings. With one correspondence round per frame (the paper) the tracked rope slid along
// its axis (segment lengths 0.8-1.12 x rest while the Bullet rope stayed within 3 %), the
// servo chased the slip and the episode stalled at 46 mm true RMSE; with the episode's
// default (3 rounds for linear objects) it converges. The 1-round run is the negative control:
// it shows this seed really exercises the failure, so the default's pass is not vacuous.
#include <catch2/catch.hpp>

#include "episode_run.h"

using namespace sb;
using namespace sb::bench;
using sb::bench::testing::Reduction;

namespace {

nlohmann::json RunT12Seed3(int rounds) {
  // The ci suite's overrides for T1.2 (assets/suites/ci.yaml), seed 3.
  EpisodeOptions eo;
  eo.linear_correspondence_rounds = rounds;
  return sb::bench::testing::RunShipped("T1.2",
                                        {"stop.duration=12", "object.surface_samples=600",
                                         "sim.dt=0.016666666666666666", "stop.threshold=0.008", "seed=3"},
                                        fmt::format("r{}", rounds), eo);
}

}  // namespace

TEST_CASE("T1.2 seed 3 (ci settings) converges with the linear-object correspondence rounds", "[slow][acceptance]") {
  const nlohmann::json j = RunT12Seed3(EpisodeOptions{}.linear_correspondence_rounds);
  INFO(j.dump(2));
  CHECK(EpisodeOptions{}.linear_correspondence_rounds == 3);
  CHECK(j["status"] == "converged");
  // The ci gate: final true shape RMSE <= 5 mm or >= 90 % reduction (measured 8.0 mm, 94 %).
  const double fin = j["shape_rmse_m"]["final"].get<double>();
  CHECK((fin <= 0.005 || Reduction(j) >= 0.9));
  // Slip bounded: measured mean 3.8 mm, max 7.3 mm (1 round: mean 6.6, max 24.5 mm).
  CHECK(j["tracking_rmse_m"]["max"].get<double>() < 0.015);
}

TEST_CASE("T1.2 seed 3 (ci settings) with one correspondence round slips (negative control)", "[slow][acceptance]") {
  const nlohmann::json j = RunT12Seed3(1);
  INFO(j.dump(2));
  // Measured: stalled, 129.6 -> 46.2 mm true RMSE (64 %), tracking max 24.5 mm.
  CHECK(j["status"] != "converged");
  CHECK(Reduction(j) < 0.9);
  CHECK(j["tracking_rmse_m"]["max"].get<double>() > 0.015);
}

TEST_CASE("EpisodeOptions::linear_correspondence_rounds < 1 is rejected", "[acceptance]") {
  const Scenario s = LoadScenario(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T1.2.yaml");
  EpisodeOptions eo;
  eo.linear_correspondence_rounds = 0;
  CHECK_THROWS_AS(RunEpisode(s, (std::filesystem::temp_directory_path() / "softbench-rope-slip-bad").string(), eo),
                  std::invalid_argument);
}
