#pragma once
/// Sweeps (assets/sweeps/*.yaml): a cartesian product of scenario key values × seeds,
/// one episode per cell, run through the cell pool (process_pool.h: child processes, temp
/// folder + rename per cell, --resume, SIGINT/SIGTERM).
///
/// File format (every key validated; unknown keys -> did-you-mean):
///   name: stiffness-paper            # folder / table name
///   description: "..."
///   scenario: T2.1                   # shipped name or path (relative to assets/scenarios), or
///   scenarios: [T2.1, T2.2]          # several (the outermost axis)
///   seeds: [1]                       # innermost axis
///   set: ["stop.duration=12"]        # fixed overrides for every cell (before the swept ones)
///   parameters:                      # one axis per key, in file order (first = slowest)
///     object.stiffness.youngs_modulus: [1e5, 3e5, 1e6]
///   zip:                             # optional: keys varied together (one axis per group)
///     - {servo.jacobian: [sim, sim, exact], servo.sim_stiffness_scale: [0.1, 10, ~]}
///   timeout: 300                     # per-cell wall-time cap [s]
///   gates: {status: [converged], max_final_shape_rmse: 0.005, min_reduction: 0.9}
/// A value is a YAML scalar or flow list, passed as `--set key=value`; `~` (null) leaves the
/// key at the scenario's value for that cell. Cell order: scenario, then the axes in order,
/// then seed (last varies fastest); cell k belongs to shard (k mod N) + 1.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "softbench/bench/suite.h"

namespace sb::bench {

/// One axis of the product: one key (a `parameters` entry) or several keys varied together
/// (a `zip` group). values[level][k] is the value of keys[k] at that level (nullopt = unset).
struct SweepAxis {
  std::vector<std::string> keys;
  std::vector<std::vector<std::optional<std::string>>> values;
};

struct SweepSpec {
  std::string file;                    ///< where it was loaded from (messages)
  std::string name = "sweep";
  std::string description;
  std::vector<std::string> scenarios;  ///< resolved paths
  std::vector<unsigned> seeds = {1};
  std::vector<std::string> set;
  std::vector<SweepAxis> axes;         ///< `parameters` entries first, then `zip` groups
  double timeout = 900.0;              ///< [s]
  GateSpec gates;                      ///< a cell's `success` = this gate passes (suite default)
};

/// One cell of the product. `values` has one entry per key of ParameterKeys().
struct SweepCell {
  size_t index = 0;                    ///< position in cartesian order (0-based)
  std::string id;                      ///< folder name, e.g. "T2.1_youngs_modulus=1e5_s1"
  std::string scenario;                ///< scenario name (file stem)
  std::string scenario_path;
  unsigned seed = 1;
  std::vector<std::optional<std::string>> values;
  std::vector<std::string> overrides;  ///< spec.set then the swept "key=value" (unset keys skipped)
  bool operator==(const SweepCell&) const = default;
};

/// Everything needed to tabulate results without the sweep file (stored as sweep.plan.json,
/// so `softbench merge` and `--resume` work from the results folders alone).
struct SweepPlan {
  std::string name, description;
  std::vector<std::string> keys;       ///< swept key paths (CSV columns), axis order
  GateSpec gates;
  std::vector<SweepCell> cells;        ///< every cell of the product, in order
  nlohmann::json ToJson() const;
  static SweepPlan FromJson(const nlohmann::json& j, const std::string& where);
};

/// Loads and validates the file: structure, then every swept value alone and every cell's
/// full override set by loading its scenario (a bad key or value fails here, naming the sweep
/// file, the key path and the value, before anything runs). `extra_set` = CLI --set, applied
/// last. Throws std::invalid_argument.
SweepSpec LoadSweep(const std::string& file, const std::vector<std::string>& extra_set = {});
/// Same from YAML text; `validate_scenarios = false` skips the scenario loads (unit tests).
SweepSpec ParseSweep(const std::string& yaml_text, const std::string& file,
                     const std::vector<std::string>& extra_set = {}, bool validate_scenarios = true);

/// Upper bound on the cells of one sweep (scenarios × Π axis lengths × seeds). Each cell is a
/// whole episode (seconds to minutes), so a larger product is a mistake in the file; without
/// the bound a few kB of YAML (three 300-value lists) enumerate ~10^7 cells and exhaust memory
/// (found by fuzz_sweep). ParseSweep and MakePlan throw std::invalid_argument above it.
inline constexpr size_t kMaxSweepCells = 100000;
/// scenarios × Π axis lengths × seeds, saturating at SIZE_MAX instead of overflowing.
size_t CountCells(const SweepSpec& spec);

/// Swept keys, flattened over the axes.
std::vector<std::string> ParameterKeys(const SweepSpec& spec);
/// The product in cartesian order with deterministic, unique, file-name-safe ids.
SweepPlan MakePlan(const SweepSpec& spec, const std::vector<std::string>& extra_set = {});
/// ShardIndices / ParseShard (cell k of N shards runs in shard (k mod N) + 1): process_pool.h.
/// Keeps [A-Za-z0-9._+-=]; other characters become '-'.
std::string SanitizeId(const std::string& text);

/// sweep.csv / sweep.md / sweep.json for the finished cells (`summaries[k]` for plan cell k;
/// empty = not run here). sweep.csv is a pure function of the plan and the summaries; its
/// timing columns (fps_*, wall_seconds) are the last ones. Returns the number of rows.
size_t WriteSweepTables(const std::string& out_dir, const SweepPlan& plan,
                        const std::vector<std::optional<nlohmann::json>>& summaries, const std::string& shard = "");

struct SweepRunOptions {
  std::string out_dir;                 ///< "" = results/<name>
  int jobs = 0;
  std::string shard;                   ///< "" or "i/N"
  bool resume = false;
  bool force = false;                  ///< rerun into a folder that already holds cells
  bool plots = true;
  bool figures = true;                 ///< per-cell shape PNGs (desired/initial/final.png)
  std::vector<std::string> set;        ///< CLI overrides (also part of the plan)
};
/// Runs the sweep. Exit code: 0 when every cell of the shard ran (failed cells are data: their
/// status and `success` are in the table), 128 + signal when interrupted (tables hold the
/// finished cells). Throws std::invalid_argument for a folder holding another plan, or
/// finished cells without resume/force.
int RunSweep(const SweepSpec& spec, const SweepRunOptions& options);

/// `softbench merge OUT DIR...`: every DIR holds sweep.plan.json of the same plan; copies the
/// finished cell folders into OUT (unless OUT is that DIR) and writes the tables for the union.
/// Returns 0 when every cell is present, 1 when some are missing (tables written anyway).
int MergeSweeps(const std::string& out_dir, const std::vector<std::string>& dirs, bool plots = true);

/// A sweep given as a path or a shipped name (assets/sweeps/NAME.yaml).
std::string ResolveSweepPath(const std::string& name_or_path);

}  // namespace sb::bench
