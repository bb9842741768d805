#include "softbench/bench/commands.h"
#include "softbench/bench/controllers.h"

#include <iostream>

#include <fmt/format.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/scenario.h"

namespace sb::bench {

namespace {
std::vector<Override> ParseOverrides(const std::vector<std::string>& set) {
  std::vector<Override> out;
  for (const auto& s : set) out.push_back(ParseOverride(s));
  return out;
}
}  // namespace

int RunCommand(const RunCommandOptions& o) {
  const std::string path = ResolveScenarioPath(o.scenario);
  std::vector<Override> ov = ParseOverrides(o.set);
  if (o.seed >= 0) ov.push_back({"seed", std::to_string(o.seed)});
  const Scenario s = LoadScenario(path, ov);
  const std::string out = o.out_dir.empty() ? "results/" + s.name : o.out_dir;
  EpisodeOptions eo;
  eo.plots = o.plots;
  eo.verbose = o.verbose;
  eo.figures = o.figures;
  eo.max_wall_seconds = o.timeout;
  const nlohmann::json summary = RunEpisode(s, out, eo);
  const std::string status = summary.value("status", std::string("error"));
  auto mm = [](const nlohmann::json& j) { return j.is_number() ? fmt::format("{:.2f}", j.get<double>() * 1e3) : "–"; };
  std::cout << fmt::format("{} seed {}: {} after {} steps; true RMSE {} → {} mm (estimate {} → {} mm); {}\n", s.name,
                           s.seed, status, summary.value("steps", 0), mm(summary["shape_rmse_m"]["initial"]),
                           mm(summary["shape_rmse_m"]["final"]), mm(summary["estimate_rmse_m"]["initial"]),
                           mm(summary["estimate_rmse_m"]["final"]), out);
  if (!summary.value("message", std::string()).empty()) std::cout << "  " << summary["message"].get<std::string>() << "\n";
  return status == "converged" ? 0 : 3;
}

int ListCommand() {
  std::cout << "Scenarios (assets/scenarios):\n";
  for (const auto& c : ListScenarios()) std::cout << fmt::format("  {:<10} {}\n", c.name, c.description);
  std::cout << "Suites (assets/suites):\n";
  for (const auto& c : ListSuites()) std::cout << fmt::format("  {:<10} {}\n", c.name, c.description);
  std::cout << "Controllers (scenario key controller.name; options under controller.options):\n";
  for (const auto& c : Controllers()) {
    std::cout << fmt::format("  {:<12} {}{}\n", c.name, c.privileged ? "[privileged] " : "", c.description);
    for (const auto& o : c.options ? c.options() : std::vector<ControllerOption>{})
      std::cout << fmt::format("    {:<18} {:<8} {}\n", o.key, o.default_value, o.help);
  }
  std::cout << "Demos:\n  sag        stiffness-vs-sag table of every object (engine sag study)\n";
  std::cout << (EpisodesAvailable() ? "episode runner: built\n"
                                    : "episode runner: NOT built (needs softbench::sim, render, tracking, servo)\n");
  return 0;
}

int ResolveCommand(const std::string& scenario, const std::vector<std::string>& set) {
  std::cout << ToYaml(LoadScenario(ResolveScenarioPath(scenario), ParseOverrides(set)));
  return 0;
}

}  // namespace sb::bench
