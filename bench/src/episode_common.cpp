// Parts of the episode that do not need the engine/controller: the summary skeleton, the
// results-folder header and the plot hook.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"

namespace sb::bench {

nlohmann::json EmptySummary(const Scenario& s) {
  using nlohmann::json;
  return json{{"scenario", s.name},
              {"seed", s.seed},
              {"status", "error"},
              {"message", ""},
              {"steps", 0},
              {"controller", s.controller.name},
              {"estimate_rmse_m", {{"initial", nullptr}, {"final", nullptr}}},
              {"shape_rmse_m", {{"initial", nullptr}, {"final", nullptr}}},
              {"tracking_rmse_m", {{"mean", nullptr}, {"max", nullptr}}},
              {"time_to_threshold_s", nullptr},
              {"time_to_converged_s", nullptr},
              {"steps_to_threshold", nullptr},
              {"fps", {{"tracking", nullptr}, {"servoing", nullptr}, {"total", nullptr}}},
              {"jacobian", s.controller.name == "arap" ? nlohmann::json(s.servo.jacobian) : nlohmann::json(nullptr)},
              {"jacobian_sigma_min", {{"mean", nullptr}, {"min", nullptr}}},
              {"servo_seconds", nullptr},
              {"wall_seconds", nullptr}};
}

void WriteEpisodeHeader(const Scenario& s, const std::string& dir) {
  WriteFileAtomic(dir + "/scenario.resolved.yaml", ToYaml(s));
  nlohmann::json meta = ToJson(CollectProvenance());
  meta["seed"] = s.seed;
  meta["scenario"] = s.name;
  WriteFileAtomic(dir + "/meta.json", DumpJson(meta));
}

bool RunPlotScript(const std::string& kind, const std::string& dir) {
  const std::string script = fmt::format("{}/../scripts/plot_{}.py", AssetsDir(), kind);
  if (!std::filesystem::exists(script)) {
    std::cerr << "warning: " << script << " not found; skipping plots\n";
    return false;
  }
  // Debian's python3 (with python3-matplotlib) first: a pyenv shim may lack matplotlib.
  const char* py = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = fmt::format("'{}' '{}' '{}' 2>&1", py, script, dir);
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    std::cerr << "warning: cannot run python3; skipping plots\n";
    return false;
  }
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = ::pclose(p);
  if (rc != 0) {
    std::cerr << "warning: plot_" << kind << ".py skipped: " << out;
    return false;
  }
  return true;
}

}  // namespace sb::bench
