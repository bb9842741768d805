#include "softbench/bench/commands.h"
#include "softbench/bench/controllers.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <utility>

#include <fmt/format.h>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/pcd.h"
#include "softbench/bench/process_pool.h"
#include "softbench/bench/scenario.h"
#include "softbench/common/object_kinds.h"
#include "softbench/controller/jacobian_variants.h"

namespace sb::bench {

namespace {
namespace fs = std::filesystem;

// The files `softbench run` writes into its folder, and the recording folder of --save-clouds
// (log.txt is the suite's, written by the parent before the episode starts, so it does not
// count as an earlier run).
const std::vector<std::string> kRunFiles = {"scenario.resolved.yaml", "meta.json", "steps.csv", "summary.json",
                                            "rmse.png", "desired.png", "initial.png", "final.png", "recording"};

std::string MmText(double v) { return std::isfinite(v) ? fmt::format("{:.1f} mm", v * 1e3) : "- mm"; }

// Progress of one episode on stderr: on a terminal one self-overwriting line (phase, frame,
// simulated time, true RMSE); otherwise (log files, pipes) one line per finished phase.
class Progress {
 public:
  explicit Progress(bool tty) : tty_(tty) {}
  void Frame(const FrameProgress& f) {
    if (f.phase != phase_) {
      EndPhase();
      phase_ = f.phase, first_frame_ = f.frame, first_time_ = last_time_ < 0 ? 0 : last_time_;
    }
    last_frame_ = f.frame, last_time_ = f.time, last_rmse_ = f.shape_rmse_m;
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    std::cerr << fmt::format("\r  {:<15} frame {:>5}  t {:7.2f} s  true RMSE {:>9}\x1b[K", phase_, f.frame, f.time,
                             MmText(f.shape_rmse_m))
              << std::flush;
  }
  void EndPhase() {
    if (phase_.empty()) return;
    const std::string line = fmt::format("  {:<15} frames {:>5}-{:<5} t {:7.2f} -> {:7.2f} s  true RMSE {}", phase_,
                                         first_frame_, last_frame_, first_time_, last_time_, MmText(last_rmse_));
    std::cerr << (tty_ ? "\r" + line + "\x1b[K\n" : line + "\n") << std::flush;
    phase_.clear();
  }

 private:
  bool tty_;
  std::string phase_;
  int first_frame_ = 0, last_frame_ = 0;
  double first_time_ = 0, last_time_ = -1, last_rmse_ = NAN;
  std::chrono::steady_clock::time_point last_draw_{};
};

// Engine-side field names (sim::ObjectSpec) in messages -> the scenario keys a user writes.
std::string PublicKeyNames(std::string msg) {
  static const std::vector<std::pair<std::string, std::string>> kMap = {
      {"object.nodes.x", "object.resolution[0]"},   {"object.nodes.y", "object.resolution[1]"},
      {"object.nodes.z", "object.resolution[2]"},   {"object.size.x", "object.size[0]"},
      {"object.size.y", "object.size[1]"},          {"object.size.z", "object.size[2]"},
      {"object.material.youngs_modulus", "object.stiffness.youngs_modulus"},
      {"object.material.poisson_ratio", "object.stiffness.poisson"},
      {"object.material.stretch_stiffness", "object.stiffness.stretch"},
      {"object.material.bend_stiffness", "object.stiffness.bending"},
      {"object.material.total_mass", "object.mass"},
      {"object.material.density", "object.density"},
      {"object.material.mass_damping", "object.mass_damping"}};
  for (const auto& [from, to] : kMap)
    for (size_t p = msg.find(from); p != std::string::npos; p = msg.find(from, p + to.size()))
      msg.replace(p, from.size(), to);
  // Engine messages without the "object." prefix (ObjectSpec::Validate("spec")).
  for (const auto& [from, to] : kMap) {
    const std::string f = "spec" + from.substr(6);
    for (size_t p = msg.find(f); p != std::string::npos; p = msg.find(f, p + to.size())) msg.replace(p, f.size(), to);
  }
  return msg;
}

}  // namespace

int RunCommand(const RunCommandOptions& o) {
  const std::string path = ResolveScenarioPath(o.scenario);
  std::vector<SourcedOverride> ov;
  for (const auto& s : o.set) ov.push_back({s, "--set"});
  if (o.seed >= 0) ov.push_back({"seed=" + std::to_string(o.seed), "--seed"});
  if (o.save_clouds && !PcdAvailable())
    throw std::invalid_argument("--save-clouds: this softbench was built without PCL (SOFTBENCH_WITH_PCL=OFF); "
                                "install libpcl-dev and reconfigure with -DSOFTBENCH_WITH_PCL=ON");
  const Scenario s = LoadScenarioWithSources(path, ov);
  const std::string out = o.out_dir.empty() ? "results/" + s.name : o.out_dir;
  // Never leave an earlier run's files (figures, steps) beside this run's summary.
  std::vector<std::string> old;
  std::error_code ec;
  for (const auto& f : kRunFiles)
    if (fs::exists(fs::path(out) / f, ec)) old.push_back(f);
  if (!old.empty() && !o.force) {
    std::string list;
    for (const auto& f : old) list += (list.empty() ? "" : ", ") + f;
    throw std::invalid_argument(fmt::format("--out {}: holds an earlier run ({}); pass --force to replace it, or "
                                            "choose another folder", out, list));
  }
  for (const auto& f : old) fs::remove_all(fs::path(out) / f, ec);

  EpisodeOptions eo;
  eo.plots = o.plots;
  eo.verbose = o.verbose;
  eo.figures = o.figures;
  eo.max_wall_seconds = o.timeout;
  if (o.save_clouds) eo.recording_dir = (fs::path(out) / "recording").string();
  Progress progress(o.progress_tty.value_or(::isatty(2) == 1));
  if (o.progress) eo.on_frame = [&progress](const FrameProgress& f) { progress.Frame(f); };
  StopSignals signals(/*second_kills=*/true);
  eo.interrupted = [] { return StopSignals::Caught() != 0; };
  nlohmann::json summary;
  try {
    summary = RunEpisode(s, out, eo);
  } catch (const std::invalid_argument& e) {
    // Found by the engine (e.g. too few nodes for the object kind): the public key, and the
    // --set that gave it, when one did.
    const std::string msg = PublicKeyNames(e.what());
    const std::string key = msg.substr(0, msg.find(" = "));
    for (auto it = o.set.rbegin(); it != o.set.rend(); ++it) {
      const std::string k = ParseOverride(*it).path;
      if (key == k || key.rfind(k + "[", 0) == 0 || key.rfind(k + ".", 0) == 0)
        throw std::invalid_argument(fmt::format("--set {}: {} (scenario {})", *it, msg, path));
    }
    throw std::invalid_argument(fmt::format("{}: {}", path, msg));
  }
  progress.EndPhase();
  const std::string status = summary.value("status", std::string("error"));
  auto mm = [](const nlohmann::json& j) { return j.is_number() ? fmt::format("{:.2f}", j.get<double>() * 1e3) : "–"; };
  std::cout << fmt::format("{} seed {}: {} after {} steps; true RMSE {} → {} mm (estimate {} → {} mm); {}\n", s.name,
                           s.seed, status, summary.value("steps", 0), mm(summary["shape_rmse_m"]["initial"]),
                           mm(summary["shape_rmse_m"]["final"]), mm(summary["estimate_rmse_m"]["initial"]),
                           mm(summary["estimate_rmse_m"]["final"]), out);
  if (!summary.value("message", std::string()).empty()) std::cout << "  " << summary["message"].get<std::string>() << "\n";
  if (StopSignals::Caught()) return 128 + StopSignals::Caught();
  return status == "converged" ? 0 : 3;
}

int ListCommand() {
  struct Section {
    std::string title;
    std::vector<CatalogueEntry> entries;
  };
  // One section per kind of shipped file; append new kinds here.
  const std::vector<Section> sections = {
      {"Scenarios (assets/scenarios, `softbench run NAME`)", ListScenarios()},
      {"Suites (assets/suites, `softbench suite NAME`)", ListSuites()},
      {"Sweeps (assets/sweeps, `softbench sweep NAME`)", ListSweeps()},
      {"Jacobian studies (`softbench jacobians assets/jacobians/NAME.yaml`)", ListJacobianStudies()},
      {"Demos (`softbench demo NAME`)", {{"sag", "", "stiffness-vs-sag table of every object (engine sag study)"}}},
  };
  for (const auto& sec : sections) {
    std::cout << sec.title << ":\n";
    size_t w = 10;
    for (const auto& c : sec.entries) w = std::max(w, c.name.size());
    for (const auto& c : sec.entries) std::cout << fmt::format("  {:<{}} {}\n", c.name, w, c.description);
  }
  std::cout << "Object kinds (registered; scenario key object.kind):\n";
  for (const auto& k : ObjectKindRegistry())
    std::cout << fmt::format("  {:<16} {}\n", k.name, k.description);
  std::cout << "Jacobian variants (registered; scenario key servo.jacobian of the arap controller):\n";
  for (const auto& v : servo::kJacobianVariants) {
    std::string tags;
    if (v.Has(servo::kPrivileged)) tags += "[privileged] ";
    if (v.Has(servo::kNumericSolve)) tags += "[numeric solve] ";
    std::cout << fmt::format("  {:<21} {}{}\n", v.name, tags, v.description);
  }
  std::cout << "Controllers (registered; scenario key controller.name, options under controller.options):\n";
  for (const auto& c : Controllers()) {
    std::cout << fmt::format("  {:<12} {}{}\n", c.name, c.privileged ? "[privileged] " : "", c.description);
    for (const auto& o : c.options ? c.options() : std::vector<ControllerOption>{})
      std::cout << fmt::format("    {:<18} {:<8} {}\n", o.key, o.default_value, o.help);
  }
  return 0;
}

int ResolveCommand(const std::string& scenario, const std::vector<std::string>& set) {
  std::vector<SourcedOverride> ov;
  for (const auto& x : set) ov.push_back({x, "--set"});
  std::cout << ToYaml(ResolveForRun(LoadScenarioWithSources(ResolveScenarioPath(scenario), ov)));
  return 0;
}

}  // namespace sb::bench
