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
  /// Also write out_dir/recording/: what the controller received, frame by frame (clouds as
  /// PCD, poses, events, true point positions), for `softbench track` (docs/recordings.md).
  bool save_clouds = false;
  bool progress = true;            ///< progress on stderr (phase, frame, true RMSE)
  std::optional<bool> progress_tty;  ///< one refreshed line (true) or one line per phase; default isatty(2)
};
/// 0 when the episode converged, 3 for any other status (the results are written either way),
/// 128 + signal after SIGINT/SIGTERM (status interrupted: partial steps.csv and summary.json kept).
/// Throws std::invalid_argument when out_dir holds an earlier run and `force` is not set.
int RunCommand(const RunCommandOptions& o);

struct TrackCommandOptions {
  std::string recording;           ///< the recording folder (docs/recordings.md)
  std::string out_dir;             ///< "" = <recording>-track
  bool force = false;              ///< replace an earlier `track` output in out_dir
};
/// Replays a recording through the arap controller's tracker: writes lattice.csv, object.csv,
/// track.csv and summary.json into out_dir (docs/recordings.md). 0 on success; bad input
/// (a missing file, a malformed row) throws std::invalid_argument naming file and field.
int TrackCommand(const TrackCommandOptions& o);

/// Prints the shipped scenarios, suites, sweeps, Jacobian studies and demos.
int ListCommand();

/// Loads (with overrides) and prints the resolved scenario YAML without running it.
int ResolveCommand(const std::string& scenario, const std::vector<std::string>& set);

}  // namespace sb::bench
