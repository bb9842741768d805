#pragma once
/// The CLI's subcommands as library functions (main.cpp only parses arguments).
/// Each returns the process exit code; bad input throws std::invalid_argument (main prints it, exit 2).
#include <optional>
#include <string>
#include <vector>

#include "softbench/bench/scenario.h"

namespace sb::bench {

struct RunCommandOptions {
  std::string scenario;            ///< path or shipped name
  std::string out_dir;             ///< "" = results/<scenario name>
  long long seed = -1;             ///< < 0: the scenario's seed
  std::vector<std::string> set;    ///< "key.path=value"
  bool plots = true;
  bool verbose = false;
  bool figures = true;             ///< desired/initial/final.png (EpisodeOptions::figures)
  double timeout = 0;              ///< wall-time cap [s], 0 = none (EpisodeOptions::max_wall_seconds)
  bool force = false;              ///< replace an earlier run's files in out_dir (else: refuse, exit 2)
  bool progress = true;            ///< progress on stderr (phase, frame, true RMSE)
  std::optional<bool> progress_tty;  ///< one refreshed line (true) or one line per phase; default isatty(2)
};
/// 0 when the episode converged, 3 for any other status (the results are written either way),
/// 128 + signal after SIGINT/SIGTERM (status interrupted: partial steps.csv and summary.json kept).
/// Throws std::invalid_argument when out_dir holds an earlier run and `force` is not set.
int RunCommand(const RunCommandOptions& o);

/// Prints the shipped scenarios, suites, sweeps, Jacobian studies and demos.
int ListCommand();

/// Loads (with overrides) and prints the resolved scenario YAML without running it.
int ResolveCommand(const std::string& scenario, const std::vector<std::string>& set);

}  // namespace sb::bench
