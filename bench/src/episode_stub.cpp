// Built while the engine/camera/tracker/servo modules are not all present: an episode writes
// its header and an "error" summary that says what is missing.
#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"
#include "softbench/controller/controller.h"

#include <stdexcept>

namespace sb::bench {

bool EpisodesAvailable() { return false; }

Scenario ResolveForRun(const Scenario& scenario) {
  Scenario s = scenario;
  FillControllerDefaults(&s);
  return s;
}

nlohmann::json RunEpisode(const Scenario& s, const std::string& dir, const EpisodeOptions&,
                          std::unique_ptr<ctrl::Controller>) {
  WriteEpisodeHeader(s, dir);
  nlohmann::json summary = EmptySummary(s);
  summary["message"] = "episode runner not built: needs softbench::sim, render, tracking and servo";
  WriteFileAtomic(dir + "/summary.json", DumpJson(summary));
  return summary;
}

nlohmann::json RunEpisode(const Scenario& s, const std::string& dir, const EpisodeOptions& o) {
  return RunEpisode(s, dir, o, nullptr);
}

}  // namespace sb::bench

// The parsers-only build registers the controllers' names and options but cannot build them.
#include "controller_factories.h"
#include "softbench/bench/commands.h"
namespace sb::bench {
void ResolveTrackingDefaults(Scenario*) {}
std::unique_ptr<ctrl::Controller> MakeArapController(const Scenario&) {
  throw std::invalid_argument("episode runner not built");
}
std::unique_ptr<ctrl::Controller> MakePythonController(const Scenario&) {
  throw std::invalid_argument("episode runner not built");
}
std::unique_ptr<ctrl::Controller> MakePoseReplayController(const Scenario&) {
  throw std::invalid_argument("episode runner not built");
}
std::unique_ptr<ctrl::Controller> MakeAdaptiveController(const Scenario&) {
  throw std::invalid_argument("episode runner not built");
}
int TrackCommand(const TrackCommandOptions&) {
  throw std::invalid_argument("track: episode runner not built (needs softbench::tracking and the PCD reader)");
}
std::vector<ctrl::OptionInfo> NoOptionList() { return {}; }
std::vector<ctrl::OptionInfo> PythonOptionList() { return {}; }
std::vector<ctrl::OptionInfo> PoseReplayOptionList() { return {}; }
std::vector<ctrl::OptionInfo> AdaptiveOptionList() { return {}; }
}  // namespace sb::bench
