// Test fixture: one episode of a shipped scenario through RunEpisode, in a scratch folder that
// is removed afterwards (no plots, no figures), for the acceptance regressions
// (test_rope_slip, test_large_rotation). Needs SOFTBENCH_ASSETS_DIR.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "softbench/bench/episode.h"
#include "softbench/bench/scenario.h"

namespace sb::bench::testing {

/// Runs assets/scenarios/<scenario>.yaml with the overrides `sets` ("key.path=value") and
/// episode options `eo` (plots/figures are switched off); returns the summary.json content.
/// `tag` keeps scratch folders of concurrent runs apart.
inline nlohmann::json RunShipped(const std::string& scenario, const std::vector<std::string>& sets,
                                 const std::string& tag, EpisodeOptions eo = {}) {
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(ParseOverride(s));
  const Scenario s = LoadScenario(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/" + scenario + ".yaml", ov);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("softbench-{}-{}-{}", scenario, getpid(), tag);
  std::filesystem::remove_all(dir);
  eo.plots = false;
  eo.figures = false;
  nlohmann::json j = RunEpisode(s, dir.string(), eo);
  std::filesystem::remove_all(dir);
  return j;
}

/// 1 − final/initial true shape RMSE (the suites' reduction gate).
inline double Reduction(const nlohmann::json& j) {
  return 1.0 - j["shape_rmse_m"]["final"].get<double>() / j["shape_rmse_m"]["initial"].get<double>();
}

}  // namespace sb::bench::testing
