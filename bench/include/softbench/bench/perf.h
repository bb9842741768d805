#pragma once
/// Speed and scaling: the `softbench perf` command and the per-stage kernels it
/// shares with the micro-benchmark program `softbench_micro` (bench/micro/).
///
/// Two kinds of numbers, never mixed:
///  - per task: the shipped scenarios run shortened, in-process, through RunEpisode; the
///    per-stage columns of their steps.csv are *wall* times of the servo-phase frames
///    (the episode runner measures wall time);
///  - per stage / scaling: the controller components timed directly on synthetic inputs
///    (a bent A4 sheet seen by a synthetic 424×240 depth camera), *thread-CPU* medians, with
///    the wall median alongside (on a shared machine wall time also counts preemption).
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace sb::bench {

// ---------------------------------------------------------------- timing
/// Medians of repeated runs [ms].
struct Timing {
  double cpu_ms = 0.0;   ///< median thread-CPU time (CLOCK_THREAD_CPUTIME_ID)
  double wall_ms = 0.0;  ///< median wall time (steady_clock)
  int reps = 0;
};
/// Runs `setup` (untimed) then `body` (timed) `reps` times after `warmup` untimed runs.
/// reps >= 1.
Timing Measure(int reps, const std::function<void()>& body, const std::function<void()>& setup = {}, int warmup = 1);
/// Median of a sample (the upper median for even sizes); NaN for an empty one.
double Median(std::vector<double> v);

// ---------------------------------------------------------------- synthetic stage inputs
/// A synthetic scene: an A4 sheet (0.297 × 0.21 m, one layer of `object_points` points in a
/// regular grid, the rest shape p^u in W), its lattice, `grippers` grippers spread along the
/// long axis holding their 8 nearest nodes, an ARAP equilibrium with the last gripper moved
/// (bent sheet; the Jacobians' input), and a 424×240 D435 depth frame (z-buffered dense
/// samples of the bent sheet, σ = 2.7 mm at 0.6 m) for the tracker.
struct StageSceneSpec {
  int object_points = 1000;                ///< p^u size (approximate: the nearest grid)
  std::array<int, 3> lattice = {8, 8, 3};  ///< lattice nodes per axis
  int grippers = 2;                        ///< 1..4
  unsigned seed = 1;
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Every Jacobian name StageOptions::jacobians accepts, in registry order ("exact_sp" after
/// "exact", "numeric_sp" after "numeric").
std::vector<std::string> StageJacobianNames();
/// The registered variant a stage name times ("exact_sp" -> "exact"); "" if none.
std::string StageJacobianVariant(const std::string& stage_name);

/// One timed stage.
struct StageTiming {
  std::string stage;  ///< filter, icp, correspondences, arap, tracking, jacobian_<variant>, control, servo_step
  Timing t;
  std::string note;   ///< sizes, e.g. "1980 cloud pts" or the Jacobian status if not ok
};

struct StageOptions {
  int reps = 31;
  int reps_numeric = 3;      ///< the numeric Jacobian is ~100× slower
  bool tracking = true;      ///< filter, icp, correspondences, arap, tracking
  /// Jacobian variants to time (default: StageJacobianNames()): every variant of
  /// softbench/controller/jacobian_variants.h the controller builds (not the runner-provided
  /// "sim"; exact and numeric form J_sg too), plus exact_sp (J_sp only: the servo's path) and
  /// numeric_sp (per gripper DOF, J_sp).
  std::vector<std::string> jacobians = StageJacobianNames();
  bool servo = true;         ///< control (the control law alone) and servo_step (exact J_sp + control)
  /// Factorisation of H_rr in exact, exact_sp and servo_step (ToString(ExactFactorization)).
  std::string factorization = "supernodal";
};

/// Builds the scene and times the stages. Throws std::invalid_argument for a bad spec and
/// std::runtime_error if the synthetic set-up fails (e.g. the tracker loses the sheet).
std::vector<StageTiming> RunStages(const StageSceneSpec& spec, const StageOptions& options);


// ---------------------------------------------------------------- the command
struct PerfOptions {
  std::string out_dir = "results/perf";
  bool quick = false;   ///< one task, tiny scaling curves (smoke test)
  int repeat = 0;       ///< repetitions per scaling point; 0 = default (quick 3, full 11)
  bool plots = true;    ///< scripts/plot_perf.py
  /// Task scenarios (names or paths); empty = every shipped scenario (quick: T2.1).
  std::vector<std::string> scenarios;
};

/// Writes perf.json, perf.md, tasks/<scenario>/ (the shortened episodes) and plots into
/// out_dir. Returns 0, or 3 if some task episode failed to produce servo-phase rows (the
/// files are written either way). Throws std::invalid_argument for bad options.
int RunPerf(const PerfOptions& options);

}  // namespace sb::bench
