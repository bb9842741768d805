#pragma once
/// Child-process cell runner shared by `softbench suite` and `softbench sweep`.
///
/// Every cell is one episode run as a child `softbench run SCENARIO --out DIR/<id>.tmp-<pid>`
/// (crash-isolated, own GL context). When the child ends, the temp folder is renamed to
/// DIR/<id>: a cell folder holding summary.json is finished, a `*.tmp-*` folder never is.
/// Consequences: kill -9 of the parent leaves finished cells plus temp folders
/// (children die with the parent through PR_SET_PDEATHSIG), and `resume` skips the finished
/// cells and deletes the temp folders of the cells it is about to run.
/// SIGINT/SIGTERM: no new cells start, the cells in flight are killed and their temp folders
/// removed, and RunCells returns with `signal` set (the caller writes its tables and exits
/// 128 + signal).
#include <signal.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sb::bench {

struct CellJob {
  std::string id;                 ///< folder name under the out dir (a valid file name)
  std::string label;              ///< shown in progress lines
  std::string scenario_path;
  unsigned seed = 1;
  std::vector<std::string> set;   ///< "key=value" overrides, in order
  /// The scenario as the caller resolved it (YAML); when non-empty it is written into the cell
  /// folder as kRequestedScenarioFile before the episode starts (`suite --resume` compares it).
  std::string requested_yaml;
};
inline constexpr const char* kRequestedScenarioFile = "scenario.requested.yaml";

struct CellPoolOptions {
  std::string out_dir;
  std::string what = "cells";     ///< progress header, e.g. "suite ci"
  int jobs = 0;                   ///< 0 = all hardware threads
  double timeout = 900.0;         ///< per-cell wall-time cap [s], passed to `run --timeout` (status timeout, partial files kept); a child still running at 1.1·timeout + 30 s is killed and its cell becomes status error
  bool resume = false;            ///< skip cells whose folder holds summary.json
  bool plots = true;              ///< false: pass --no-plots to the children
  bool figures = true;            ///< false: pass --no-figures to the children (no shape PNGs)
};

struct CellPoolResult {
  /// One per job, in job order; empty = not finished (interrupted before it ended).
  std::vector<std::optional<nlohmann::json>> summaries;
  size_t resumed = 0;             ///< cells skipped because already finished
  int signal = 0;                 ///< SIGINT / SIGTERM when interrupted, else 0
};

/// Runs the cells (at most `jobs` children at a time), prints one progress line per finished
/// cell with elapsed time and ETA. A child that crashes, times out or writes no summary
/// yields an "error" summary (written into its cell folder), never an exception.
/// Precondition: ids are unique. Installs SIGINT/SIGTERM handlers for its duration only.
CellPoolResult RunCells(const std::vector<CellJob>& jobs, const CellPoolOptions& options);

/// True when DIR/<id>/summary.json exists (the cell finished in an earlier run).
bool CellFinished(const std::string& out_dir, const std::string& id);

/// Removes DIR/<id>.tmp-* folders for the given ids (left by a killed run). Returns how many.
size_t RemoveStaleCellTemps(const std::string& out_dir, const std::vector<std::string>& ids);

/// Records SIGINT/SIGTERM instead of dying, for its lifetime (the previous handlers come back
/// after). `second_kills`: the first signal is recorded, a second one has the default effect.
/// One at a time per process (the pool and `softbench run` each install one).
class StopSignals {
 public:
  explicit StopSignals(bool second_kills = false);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal caught since construction, 0 if none (async-signal-safe to poll).
  static int Caught();

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

/// Indices of the cells of shard `i` of `n` (1-based i): k with k mod n == i − 1.
/// Throws std::invalid_argument unless 1 ≤ i ≤ n.
std::vector<size_t> ShardIndices(size_t num_cells, int i, int n);
/// Parses "i/N" (1-based). Throws std::invalid_argument naming the text.
std::pair<int, int> ParseShard(const std::string& text);
/// "1m05s" / "42s" ("?" if not finite).
std::string FormatDuration(double seconds);

}  // namespace sb::bench
