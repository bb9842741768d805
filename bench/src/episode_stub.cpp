// Built while the engine/camera/tracker/servo modules are not all present: an episode writes
// its header and an "error" summary that says what is missing.
#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"

namespace sb::bench {

bool EpisodesAvailable() { return false; }

nlohmann::json RunEpisode(const Scenario& s, const std::string& dir, const EpisodeOptions&) {
  WriteEpisodeHeader(s, dir);
  nlohmann::json summary = EmptySummary(s);
  summary["message"] = "episode runner not built: needs softbench::sim, render, tracking and servo";
  WriteFileAtomic(dir + "/summary.json", DumpJson(summary));
  return summary;
}

}  // namespace sb::bench
