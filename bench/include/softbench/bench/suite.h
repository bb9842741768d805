#pragma once
/// Suites (assets/suites/*.yaml): a list of scenarios × seeds with overrides and gates.
/// Each episode runs in a child process (`softbench run`), so episodes own their world and GL
/// context and a crash takes down one cell only; each folder appears atomically (temp + rename)
/// and `resume` skips the finished ones. Writes into out_dir: one folder per episode,
/// summary.md, summary.csv, summary.json {episodes, gates{passed, failures}}, fps.png.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "softbench/bench/process_pool.h"

namespace sb::bench {

/// Pass when status ∈ `status` and (if any accuracy criterion is enabled) final true shape
/// RMSE ≤ max_final_shape_rmse OR its reduction ≥ min_reduction.
struct GateSpec {
  std::vector<std::string> status = {"converged"};
  double max_final_shape_rmse = 0.005;  ///< [m]; 0 = not checked
  double min_reduction = 0.9;           ///< 1 − final/initial [-]; 0 = not checked
  /// Inverts the gate: passes when the criteria above FAIL (S2 must fail, as in the paper:
  /// judged on the true shape, so a tracker that "converges" to a wrong shape still counts as failing).
  bool expect_failure = false;
  bool operator==(const GateSpec&) const = default;
};

struct SuiteEpisodeSpec {
  std::string scenario;              ///< shipped name or path (relative to assets/scenarios)
  std::string name;                  ///< folder/row name; "" = the scenario's name
  std::vector<unsigned> seeds;       ///< empty = the suite's seeds
  std::vector<std::string> set;      ///< extra "key=value" overrides
  std::optional<GateSpec> gates;     ///< empty = the suite's gates
  bool operator==(const SuiteEpisodeSpec&) const = default;
};

struct SuiteSpec {
  std::string file;                  ///< where it was loaded from (messages); not a YAML key
  std::string name = "suite";
  std::string description;
  std::vector<unsigned> seeds = {1};
  std::vector<std::string> set;      ///< overrides for every episode (before the episode's own)
  GateSpec gates;
  double timeout = 900.0;            ///< per-episode wall-time cap [s] (`run --timeout`: status "timeout"); see PoolOptions
  std::vector<SuiteEpisodeSpec> episodes;
};

/// Loads and validates (unknown keys → did-you-mean, like scenarios). Throws std::invalid_argument.
SuiteSpec LoadSuite(const std::string& file);

struct SuiteRunOptions {
  std::string out_dir;
  int jobs = 0;                       ///< 0 = all hardware threads
  std::vector<std::string> set;       ///< CLI overrides applied last to every episode
  bool plots = true;
  bool figures = true;                ///< per-episode shape PNGs (desired/initial/final.png)
  /// Skip episodes whose folder already holds summary.json (see process_pool.h). Without it,
  /// every episode reruns and replaces its folder when it finishes.
  bool resume = false;
  bool report = true;                 ///< write report.html (scripts/plot_report.py; needs python3 only)
  /// "i/N": run only the episodes k with k mod N = i − 1 (1-based i; a job array task). The
  /// tables then cover every episode finished in out_dir (shards may share it), are marked
  /// incomplete until all are, and the exit status is 0 once the shard's episodes ran (gates
  /// are judged by a final `--resume` run over the whole suite). No plots, no report.
  std::string shard;
};

/// One planned episode of a suite: the cell job (its overrides, and the scenario as resolved from
/// the files and overrides, written into the cell folder as kRequestedScenarioFile), its gate and
/// its row name.
struct SuiteCell {
  CellJob job;
  GateSpec gate;
  std::string name;
};
/// The suite's episodes in order, each validated by loading its scenario with every override
/// (suite `set`, the episode's `set`, `cli_set`, the seed). Throws std::invalid_argument naming
/// the row, the override and its source ("--set" or the suite file's key) for the first bad one.
std::vector<SuiteCell> PlanSuite(const SuiteSpec& suite, const std::vector<std::string>& cli_set = {});
/// For --resume: throws std::invalid_argument when a finished cell in out_dir was run with a
/// different requested scenario (naming the first differing key) or has no record of it.
void CheckResumable(const std::vector<SuiteCell>& cells, const std::string& out_dir);

/// How complete a suite's tables are (summary.json episodes_planned / _finished / _missing).
struct SuiteProgress {
  size_t planned = 0;                 ///< 0 = as many as there are summaries
  size_t resumed = 0;                 ///< finished in an earlier run (--resume)
  std::vector<std::string> missing;   ///< cell ids without a summary
  bool interrupted = false;
};

/// Evaluates one gate on an episode summary; returns "" on pass, else why it failed.
std::string CheckGate(const GateSpec& gate, const nlohmann::json& summary);

/// Throws std::invalid_argument "<file>: <key>.status[i] = x: must be one of ..." for an unknown status.
void ValidateGate(const GateSpec& gate, const std::string& file, const std::string& key);

/// Runs the suite; returns the process exit code (0 = all gates passed, 1 = a gate failed,
/// 128 + signal when interrupted by SIGINT/SIGTERM: the tables then hold the finished episodes;
/// with a shard, 0 once its episodes ran). Throws std::invalid_argument for a bad shard, or for
/// --resume over episodes run with other settings.
int RunSuite(const SuiteSpec& suite, const SuiteRunOptions& options);

/// Writes summary.md/csv/json for already-finished episode summaries (used by RunSuite).
/// `gates` holds the per-row gate result ("" = pass). Returns true if every gate passed AND
/// every planned episode finished (an incomplete suite is never "passed": summary.md says
/// INCOMPLETE and summary.json has complete = false, gates.passed = false).
bool WriteSuiteSummary(const std::string& out_dir, const std::string& suite_name,
                       const std::vector<nlohmann::json>& summaries, const std::vector<std::string>& gate_failures,
                       const SuiteProgress& progress = {});

/// Runs scripts/plot_report.py on a suite or sweep folder (summary.json or sweep.json):
/// report.html, one static page (tables, each episode's figures and RMSE plot, failures with
/// their messages). Warns on stderr and returns false when python3 or the script fails
/// (standard library only: no matplotlib needed). Never throws.
bool WriteReport(const std::string& dir);

}  // namespace sb::bench
