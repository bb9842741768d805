// softbench CLI: argument parsing only (CLI11); every command lives in softbench::bench.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>

#include "softbench/bench/catalogue.h"
#include "softbench/bench/commands.h"
#include "softbench/bench/demo_sag.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/jacobians.h"
#include "softbench/bench/perf.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/scenario.h"
#include "softbench/bench/suite.h"
#include "softbench/bench/sweep.h"

namespace {

// Strict option values: every check names the option, the value and what is expected (CLI11's
// own range messages print the type's limits, e.g. a 300-digit double).
CLI::Validator IntIn(const std::string& option, long long lo, long long hi, const std::string& meaning = "") {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        long long x = 0;
        size_t pos = 0;
        try {
          x = std::stoll(v, &pos);
        } catch (const std::exception&) {
          pos = 0;
        }
        if (pos == 0 || pos != v.size() || x < lo || x > hi)
          return fmt::format("{} {}: expected an integer in [{}, {}]{}", option, v.empty() ? "''" : v, lo, hi, meaning);
        return "";
      },
      "");
}

CLI::Validator SecondsAtLeastZero(const std::string& option, const std::string& meaning) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        double x = NAN;
        size_t pos = 0;
        try {
          x = std::stod(v, &pos);
        } catch (const std::exception&) {
          pos = 0;
        }
        if (pos == 0 || pos != v.size() || !std::isfinite(x) || x < 0 || x > 1e6)
          return fmt::format("{} {}: expected seconds in [0, 1e6]{}", option, v.empty() ? "''" : v, meaning);
        return "";
      },
      "");
}

CLI::Validator NonEmpty(const std::string& option) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        return v.empty() ? option + " '': expected a folder path (omit the option for the default)" : "";
      },
      "");
}

// A validator from a parser that throws std::invalid_argument with the message.
CLI::Validator Parses(std::function<void(const std::string&)> parse) {
  return CLI::Validator(
      [parse](std::string& v) -> std::string {
        try {
          parse(v);
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
        return "";
      },
      "");
}
CLI::Validator OverrideText() { return Parses([](const std::string& v) { sb::bench::ParseOverride(v); }); }
CLI::Validator ShardText() { return Parses([](const std::string& v) { sb::bench::ParseShard(v); }); }

// First argument that is not an option: the subcommand the user meant.
std::string UnknownSubcommandMessage(const CLI::App& app, const std::string& given) {
  std::string names, best;
  int best_d = 1 << 30;
  for (const auto* sc : app.get_subcommands([](const CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sc->get_name();
    const int d = sb::bench::EditDistance(given, sc->get_name());
    if (d < best_d) best_d = d, best = sc->get_name();
  }
  std::string msg = fmt::format("unknown subcommand '{}'", given);
  if (best_d <= 2) msg += fmt::format(" (did you mean '{}'?)", best);
  return msg + "; subcommands: " + names + " (softbench --help)";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softbench: shape-servoing benchmark on Bullet soft bodies (see results/README.md)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", sb::bench::VersionString() +
                                        (sb::bench::EpisodesAvailable()
                                             ? ""
                                             : "\nepisode runner: NOT built (needs softbench::sim, render, tracking, servo)"));

  sb::bench::RunCommandOptions run;
  auto* run_cmd = app.add_subcommand("run", "Run one scenario (one episode) and write its results folder");
  run_cmd->add_option("scenario", run.scenario, "Scenario YAML file or shipped name (see `softbench list`)")->required();
  run_cmd->add_option("--out", run.out_dir, "Results folder (default results/<scenario name>); must not hold an earlier run unless --force")
      ->check(NonEmpty("--out"));
  run_cmd->add_flag("--force", run.force, "Replace the results of an earlier run in --out");
  run_cmd->add_option("--seed", run.seed, "Seed in [0, 4294967295] (overrides the scenario's)")
      ->check(IntIn("--seed", 0, 4294967295LL));
  run_cmd->add_option("--set", run.set, "Override any scenario key: --set servo.gain=0.5 (repeatable)")
      ->take_all()
      ->check(OverrideText());
  bool run_no_plots = false;
  run_cmd->add_flag("--no-plots", run_no_plots, "Do not call the plotting script");
  run_cmd->add_flag("-v,--verbose", run.verbose, "One line per servo frame on stderr");
  bool run_no_figures = false;
  run_cmd->add_flag("--no-figures", run_no_figures, "Do not write desired/initial/final.png");
  run_cmd->add_flag("--save-clouds", run.save_clouds,
                    "Also write OUT/recording/: every frame's cloud (PCD), poses and events, for `softbench track`");
  run_cmd->add_option("--timeout", run.timeout, "Wall-time cap of the episode [s] (status timeout); 0 = none")
      ->check(SecondsAtLeastZero("--timeout", " (0 = no cap)"));

  std::string suite_name;
  sb::bench::SuiteRunOptions suite;
  auto* suite_cmd = app.add_subcommand("suite", "Run a suite of episodes in parallel; exits 1 if a gate fails");
  suite_cmd->add_option("suite", suite_name, "Suite YAML file or shipped name (ci, paper)")->required();
  suite_cmd->add_option("--out", suite.out_dir, "Results folder (default results/<suite name>)")->check(NonEmpty("--out"));
  suite_cmd->add_option("-j,--jobs", suite.jobs, "Episodes in parallel, >= 1 (default: all cores)")
      ->check(IntIn("--jobs", 1, 1024, " (omit it for all cores)"));
  suite_cmd->add_option("--set", suite.set,
                        "Override a key in every episode, after the episode's own `set` (so it wins over it; repeatable)")
      ->take_all()
      ->check(OverrideText());
  bool suite_no_plots = false;
  suite_cmd->add_flag("--no-plots", suite_no_plots, "Do not call the plotting scripts");
  bool suite_no_figures = false;
  suite_cmd->add_flag("--no-figures", suite_no_figures, "Episodes write no shape PNGs");
  suite_cmd->add_option("--shard", suite.shard,
                        "Run shard i of N (1-based, e.g. 2/8) into a folder the shards share; a final --resume "
                        "run writes the whole table")
      ->check(ShardText());
  suite_cmd->add_flag("--resume", suite.resume,
                      "Skip finished episodes (folders with summary.json) run with the same resolved scenario");

  std::string sweep_name;
  sb::bench::SweepRunOptions sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "Run a parameter sweep (cartesian product of scenario keys x seeds)");
  sweep_cmd->add_option("sweep", sweep_name, "Sweep YAML file or shipped name (assets/sweeps)")->required();
  sweep_cmd->add_option("--out", sweep.out_dir, "Results folder (default results/<sweep name>)")->check(NonEmpty("--out"));
  sweep_cmd->add_option("-j,--jobs", sweep.jobs, "Cells in parallel, >= 1 (default: all cores)")
      ->check(IntIn("--jobs", 1, 1024, " (omit it for all cores)"));
  sweep_cmd->add_option("--shard", sweep.shard, "Run shard i of N (1-based, e.g. 2/8): cells k with k mod N = i-1")
      ->check(ShardText());
  sweep_cmd->add_flag("--resume", sweep.resume, "Skip finished cells (folders with summary.json)");
  sweep_cmd->add_flag("--force", sweep.force, "Start over in a folder that already holds cells of this sweep");
  sweep_cmd->add_option("--set", sweep.set, "Override a key in every cell (repeatable)")->take_all()->check(OverrideText());
  bool sweep_no_plots = false;
  sweep_cmd->add_flag("--no-plots", sweep_no_plots, "Do not call scripts/plot_sweep.py");
  bool sweep_no_figures = false;
  sweep_cmd->add_flag("--no-figures", sweep_no_figures, "Cells write no shape PNGs");

  std::string merge_out;
  std::vector<std::string> merge_dirs;
  bool merge_no_plots = false;
  auto* merge_cmd = app.add_subcommand("merge", "Merge sweep shard folders into one table (OUT may be one of them)");
  merge_cmd->add_option("out", merge_out, "Output folder")->required();
  merge_cmd->add_option("dirs", merge_dirs, "Shard folders")->required();
  merge_cmd->add_flag("--no-plots", merge_no_plots, "Do not call scripts/plot_sweep.py");

  app.add_subcommand("list", "List the shipped scenarios, suites, sweeps, Jacobian studies and demos");

  std::string resolve_name;
  std::vector<std::string> resolve_set;
  auto* resolve_cmd = app.add_subcommand("resolve", "Print a scenario with every default filled in (no run)");
  resolve_cmd->add_option("scenario", resolve_name, "Scenario YAML file or shipped name")->required();
  resolve_cmd->add_option("--set", resolve_set, "Override a key (repeatable)")->take_all()->check(OverrideText());

  sb::bench::DemoSagOptions sag;
  auto* demo_cmd = app.add_subcommand("demo", "Engine demonstrations");
  demo_cmd->require_subcommand(1);
  auto* sag_cmd = demo_cmd->add_subcommand("sag", "Stiffness-vs-sag table of every object (engine sag study)");
  sag_cmd->add_option("--out", sag.out_dir, "Output folder for sag.md / sag.csv")->check(NonEmpty("--out"));
  sag_cmd->add_option("--values", sag.values, "Stiffness values per object (log-spaced over two decades)")
      ->check(CLI::Range(2, 20));
  sag_cmd->add_flag("--quick", sag.quick, "Two objects, three values (smoke test)");

  sb::bench::PerfOptions perf;
  auto* perf_cmd = app.add_subcommand("perf", "Per-frame cost of the shipped tasks and scaling curves (perf.json, perf.md)");
  perf_cmd->add_option("--out", perf.out_dir, "Output folder (default results/perf)")->check(NonEmpty("--out"));
  perf_cmd->add_flag("--quick", perf.quick, "One task, tiny scaling curves (smoke test)");
  perf_cmd->add_option("--repeat", perf.repeat, "Repetitions per timed point, >= 1 (default 11, quick 3)")
      ->check(IntIn("--repeat", 1, 1000, " (omit it for the default)"));
  perf_cmd->add_option("--scenario", perf.scenarios, "Task scenarios to time (repeatable; default every shipped one)");
  bool perf_no_plots = false;
  perf_cmd->add_flag("--no-plots", perf_no_plots, "Do not call scripts/plot_perf.py");

  sb::bench::JacobiansCommandOptions jac;
  auto* jac_cmd = app.add_subcommand(
      "jacobians", "Every Jacobian variant on the same states of one episode (jacobians.json/csv); or a study file");
  jac_cmd->add_option("scenario", jac.scenario, "Scenario (path or shipped name) or a study file (assets/jacobians/)")
      ->required();
  jac_cmd->add_option("--out", jac.out_dir, "Results folder (default results/jacobians_<name>)")->check(NonEmpty("--out"));
  jac_cmd->add_option("--frames", jac.frames, "N = every N-th servo frame, or a list a,b,c (default 15)");
  jac_cmd->add_option("--twists", jac.twists, "Random gripper twists per frame for the motion cosines (default 8)")
      ->check(IntIn("--twists", 1, 10000));
  jac_cmd->add_flag("--dump", jac.dump,
                    "Write every J_sp as Matrix Market (matrices/step<N>_<variant>.mtx) and its inputs "
                    "(matrices/step<N>_inputs/)");
  jac_cmd->add_option("--reference-max-iterations", jac.reference_max_iterations,
                      "Flip-flop cap of the numeric reference (default 20000); a frame where it is hit is flagged "
                      "not_converged and left out")
      ->check(IntIn("--reference-max-iterations", 1, 10000000));
  jac_cmd->add_option("--set", jac.set, "Override a scenario key (repeatable)")->take_all()->check(OverrideText());
  jac_cmd->add_option("--seed", jac.seed, "Seed in [0, 4294967295] (overrides the scenario's)")
      ->check(IntIn("--seed", 0, 4294967295LL));
  bool jac_no_plots = false;
  jac_cmd->add_flag("--no-plots", jac_no_plots, "Do not call scripts/plot_jacobians.py");

  sb::bench::TrackCommandOptions track;
  auto* track_cmd = app.add_subcommand(
      "track", "Replay a recording (run --save-clouds, or a real robot's) through the tracker (docs/recordings.md)");
  track_cmd->add_option("recording", track.recording, "Recording folder")->required();
  track_cmd->add_option("--out", track.out_dir, "Output folder (default <recording>-track)")->check(NonEmpty("--out"));
  track_cmd->add_flag("--force", track.force, "Replace an earlier track output in --out");

  // A first argument that is neither an option nor a subcommand: say so (CLI11 would report
  // "A subcommand is required").
  const auto known = [&app](const std::string& name) {
    return !app.get_subcommands([&](const CLI::App* sc) { return sc->get_name() == name; }).empty();
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::cerr << "softbench: " << UnknownSubcommandMessage(app, argv[1]) << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Bad command line: exit 2 like every other input error (scenario, suite, sweep files).
    // CLI11 prefixes the option name ("--seed: "); the validators' messages start with it too.
    std::string msg = e.what();
    const auto colon = msg.find(": ");
    if (msg.rfind("--", 0) == 0 && colon != std::string::npos && msg.compare(colon + 2, colon + 1, msg.substr(0, colon) + " ") == 0)
      msg = msg.substr(colon + 2);
    std::cerr << "softbench: " << msg << "\n";
    if (e.get_name() == "RequiredError" || e.get_name() == "ExtrasError") std::cerr << "  (softbench --help)\n";
    return 2;
  }
  try {
    if (*run_cmd) {
      run.plots = !run_no_plots;
      run.figures = !run_no_figures;
      return sb::bench::RunCommand(run);
    }
    if (*track_cmd) return sb::bench::TrackCommand(track);
    if (*suite_cmd) {
      const sb::bench::SuiteSpec spec = sb::bench::LoadSuite(sb::bench::ResolveSuitePath(suite_name));
      if (suite.out_dir.empty()) suite.out_dir = "results/" + spec.name;
      suite.plots = !suite_no_plots;
      suite.figures = !suite_no_figures;
      return sb::bench::RunSuite(spec, suite);
    }
    if (*sweep_cmd) {
      const sb::bench::SweepSpec spec = sb::bench::LoadSweep(sb::bench::ResolveSweepPath(sweep_name), sweep.set);
      if (sweep.shard.size()) sb::bench::ParseShard(sweep.shard);
      sweep.plots = !sweep_no_plots;
      sweep.figures = !sweep_no_figures;
      return sb::bench::RunSweep(spec, sweep);
    }
    if (*merge_cmd) return sb::bench::MergeSweeps(merge_out, merge_dirs, !merge_no_plots);
    if (app.got_subcommand("list")) return sb::bench::ListCommand();
    if (*resolve_cmd) return sb::bench::ResolveCommand(resolve_name, resolve_set);
    if (*sag_cmd) return sb::bench::RunDemoSag(sag);
    if (*jac_cmd) {
      jac.plots = !jac_no_plots;
      return sb::bench::JacobiansCommand(jac);
    }
#ifdef SOFTBENCH_HAVE_EPISODES
    if (*perf_cmd) {
      perf.plots = !perf_no_plots;
      return sb::bench::RunPerf(perf);
    }
#else
    if (*perf_cmd) throw std::runtime_error("perf: this build has no engine/controller modules");
#endif
  } catch (const std::invalid_argument& e) {
    std::cerr << "softbench: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "softbench: error: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
