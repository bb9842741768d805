// RunEpisode and the step-wise Env: thin wrappers over EpisodeRunner (episode_runner.h).
#include <fmt/format.h>

#include "episode_runner.h"
#include "softbench/bench/controllers.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"
#include "controller_factories.h"

namespace sb::bench {

bool EpisodesAvailable() { return true; }

Scenario ResolveForRun(const Scenario& scenario) {
  Scenario s = scenario;
  ResolveEngineDefaults(&s);           // throws std::invalid_argument for a bad object spec
  s.Validate(s.name + " (resolved)");  // rules that need the engine's sizes (grasp points on the object)
  FillControllerDefaults(&s);
  ResolveTrackingDefaults(&s);
  return s;
}

namespace {
Scenario Resolved(const Scenario& scenario) { return ResolveForRun(scenario); }
void CheckOptions(const EpisodeOptions& o) {
  if (!(o.max_wall_seconds >= 0))
    throw std::invalid_argument(fmt::format("max_wall_seconds = {}: must be >= 0 (0 = no cap)", o.max_wall_seconds));
}
}  // namespace

nlohmann::json RunEpisode(const Scenario& scenario, const std::string& dir, const EpisodeOptions& options,
                          std::unique_ptr<ctrl::Controller> controller) {
  CheckOptions(options);
  const Scenario s = Resolved(scenario);
  WriteEpisodeHeader(s, dir);
  if (!controller) {
    try {
      controller = FindController(s.controller.name).make(s);
    } catch (const std::exception& e) {
      nlohmann::json summary = EmptySummary(s);
      summary["message"] = fmt::format("controller '{}': {}", s.controller.name, e.what());
      WriteFileAtomic(dir + "/summary.json", DumpJson(summary));
      return summary;
    }
  }
  EpisodeRunner r(s, dir, options, std::move(controller));
  return r.Run();
}

nlohmann::json RunEpisode(const Scenario& scenario, const std::string& dir, const EpisodeOptions& options) {
  return RunEpisode(scenario, dir, options, nullptr);
}

// ---- Env -----------------------------------------------------------------------------------
Env::Env(const Scenario& scenario, std::string out_dir) : s_(Resolved(scenario)), dir_(std::move(out_dir)) {}
Env::~Env() = default;

EnvStep Env::Current() const {
  EnvStep st;
  const ctrl::Observation& o = runner_->LastObservation();
  st.obs.time = o.time, st.obs.phase_time = o.phase_time, st.obs.phase = o.phase;
  if (o.cloud) st.obs.cloud = o.cloud->p_W;
  st.obs.depth_width = o.depth.width, st.obs.depth_height = o.depth.height;
  if (o.depth.z) st.obs.depth.assign(o.depth.z, o.depth.z + static_cast<size_t>(o.depth.width) * o.depth.height);
  st.obs.X_WG = o.X_WG;
  st.shape_rmse_m = runner_->LastShapeRmse();
  st.done = runner_->Ended();
  st.status = st.done ? runner_->Status() : "running";
  return st;
}

EnvStep Env::Reset() {
  if (!dir_.empty()) WriteEpisodeHeader(s_, dir_);
  EpisodeOptions eo;
  eo.plots = false;
  runner_ = std::make_unique<EpisodeRunner>(s_, dir_, eo, nullptr);
  try {
    runner_->Start();
  } catch (const EpisodeError& e) {
    runner_->Fail(e.status, e.what());
  }
  return Current();
}

EnvStep Env::Step(const std::vector<Twist>& twists) {
  if (!runner_) throw std::logic_error("Env::Step before Env::Reset");
  if (twists.size() != s_.grippers.size())
    throw std::invalid_argument(fmt::format("twists: {} given for {} grippers", twists.size(), s_.grippers.size()));
  for (size_t g = 0; g < twists.size(); ++g)
    if (!twists[g].IsFinite()) throw std::invalid_argument(fmt::format("twists[{}]: not finite", g));
  if (!runner_->Ended()) {
    try {
      runner_->ServoFrame(&twists);
    } catch (const EpisodeError& e) {
      runner_->Fail(e.status, e.what());
    }
  }
  return Current();
}

const ctrl::EpisodeInfo& Env::Info() const {
  if (!runner_) throw std::logic_error("Env::Info before Env::Reset");
  return runner_->Info();
}

nlohmann::json Env::Close() {
  if (!runner_) throw std::logic_error("Env::Close before Env::Reset");
  return runner_->Finish();
}

}  // namespace sb::bench
