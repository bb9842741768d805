#pragma once
/// One episode (paper §VI-A): rest → grasp → track → desired path (record s* and the true
/// desired surface) → initial path (re-grasp if asked) → servo until a stop criterion.
/// Writes into out_dir: scenario.resolved.yaml, meta.json, steps.csv, summary.json (and plots,
/// and the shape figures desired.png / initial.png / final.png, see figures.h).
#include <nlohmann/json.hpp>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "softbench/bench/scenario.h"
#include "softbench/common/geometry.h"

// Forward declarations keep the engine and controller headers out of this one.
namespace sb::sim {
class SimWorld;
struct SurfaceSample;
}  // namespace sb::sim
namespace sb::lattice {
class LatticeModel;
}
namespace sb::servo {
struct NodePartition;
}
namespace sb::ctrl {
class Controller;
struct EpisodeInfo;
}

namespace sb::bench {

/// What a servo probe sees at one servo frame, just before the controller's Step (all
/// pointers valid only during the call). The world is the ground truth: a probe may Clone it
/// but must not step it (const).
struct ServoProbeContext {
  int step = 0;                          ///< servo frame index (0 = first servo frame)
  double time = 0.0;                     ///< simulated time since the servo phase began [s]
  const Scenario* scenario = nullptr;    ///< resolved scenario
  const lattice::LatticeModel* model = nullptr;
  const servo::NodePartition* partition = nullptr;   ///< the controller's partition
  const Points* s = nullptr;             ///< tracked lattice s^c (3×nl) [m]
  const std::vector<Mat3>* R = nullptr;  ///< tracker rotations at s^c (lattice::Rotations)
  const Points* target = nullptr;        ///< current target lattice (3×nl) [m]
  std::vector<Isometry3> X_WG;           ///< gripper poses (world) [m]
  const sim::SimWorld* world = nullptr;  ///< ground truth (read-only)
  const std::vector<sim::SurfaceSample>* samples = nullptr;  ///< rest-surface samples (truth side)
  const Points* p_u = nullptr;           ///< their rest positions = the controller's p^u [m]
};
using ServoProbe = std::function<void(const ServoProbeContext&)>;

/// Episode statuses (summary.json "status"), decided from the ground truth:
///  converged: the true shape RMSE of the servoed region < stop.threshold for stop.hold s;
///  stalled: the controller stopped (done) and the true RMSE did not settle below the
///           threshold within stop.hold of still grippers, or the servo-phase cap was reached
///           (stop.duration / stop.max_steps; message "servo-phase cap reached (N steps)");
///  diverged: the true RMSE grew beyond stop.diverge_factor × initial, or the simulation diverged;
///  tracking_lost: the controller reported the object lost for 16 frames in a row;
///  timeout: the wall-time cap EpisodeOptions::max_wall_seconds was exceeded (checked once per
///           frame, any phase); steps.csv holds the frames run so far and summary.json is written.
///  interrupted: EpisodeOptions::interrupted returned true (e.g. Ctrl-C on `softbench run`);
///           checked once per frame, any phase; steps.csv holds the frames run so far.
///  error: the episode could not run, or the controller failed (an exception, a non-finite twist,
///           a wrong twist count; the message names the controller).

/// What EpisodeOptions::on_frame sees after every frame (any phase).
struct FrameProgress {
  std::string phase;          ///< steps.csv `phase`
  int frame = 0;              ///< frames run so far in the episode (1 = first)
  double time = 0;            ///< simulated time since the episode started [s]
  double shape_rmse_m = NAN;  ///< true shape RMSE (NaN before the desired shape is recorded)
};

struct EpisodeOptions {
  bool plots = true;    ///< call scripts/plot_episode.py (skipped with a warning if unavailable)
  bool verbose = false; ///< one line per servo frame on stderr
  /// Write desired.png / initial.png / final.png (true surfaces, see figures.h). A figure that
  /// fails is a warning appended to summary "message", never a failed episode.
  bool figures = true;
  double max_wall_seconds = 0;  ///< wall-time cap of the whole episode [s]; 0 = none; < 0 invalid
  /// Called at every servo frame before the controller step (e.g. `softbench jacobians`).
  /// Its cost is not counted in the servo timings. Exceptions end the episode (status error).
  ServoProbe servo_probe;
  /// Polled once per frame in every phase; true ends the episode with status "interrupted"
  /// (partial steps.csv kept, summary.json written). Empty = never.
  std::function<bool()> interrupted;
  /// Called after every frame (progress display). Empty = none.
  std::function<void(const FrameProgress&)> on_frame;
  /// Non-empty: write a recording of what the controller receives into this folder (every
  /// frame's cloud as PCD, poses, events, the true point positions; docs/recordings.md).
  std::string recording_dir;
};

/// Never throws for numerical outcomes (they become the status); throws std::invalid_argument
/// only for a scenario the engine/controller reject at construction. Returns summary.json.
nlohmann::json RunEpisode(const Scenario& scenario, const std::string& out_dir, const EpisodeOptions& options = {});
/// Same, with the given controller instead of the registered `scenario.controller.name`
/// (e.g. a Python object); summary.json "controller" still names scenario.controller.name.
nlohmann::json RunEpisode(const Scenario& scenario, const std::string& out_dir, const EpisodeOptions& options,
                          std::unique_ptr<ctrl::Controller> controller);

/// One observation of a step-wise episode, owning its data (Env).
struct EnvObservation {
  double time = 0, phase_time = 0;  ///< [s] since the episode / the phase began
  std::string phase;
  Points cloud;                     ///< 3×M noisy object points, world [m]
  int depth_width = 0, depth_height = 0;
  std::vector<float> depth;         ///< row-major depth [m], 0 = no return
  std::vector<Isometry3> X_WG;      ///< gripper poses (world)
};
struct EnvStep {
  EnvObservation obs;
  double shape_rmse_m = NAN;        ///< ground truth: true shape RMSE of the servoed region [m]
  bool done = false;                ///< the episode has ended (see status)
  std::string status = "running";   ///< "running" or the episode's final status
};

/// A step-wise episode for users who drive their own loop (the Python `softbench.Env`):
/// Reset() runs the scripted phases (grasp, desired path, initial path) and returns the first
/// servo-phase observation; Step() applies one twist per gripper for one control period.
/// The same stop rules as RunEpisode end it (status in EnvStep). Deterministic: the same
/// scenario and seed give the same observations.
class Env {
 public:
  /// out_dir "" = write no files; else the results folder of RunEpisode, written by Close().
  explicit Env(const Scenario& scenario, std::string out_dir = "");
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;
  EnvStep Reset();
  /// Throws std::invalid_argument for a wrong twist count or a non-finite twist, std::logic_error
  /// before Reset().
  EnvStep Step(const std::vector<Twist>& twists);
  const ctrl::EpisodeInfo& Info() const;
  /// Ends the episode (writes the results when out_dir was given) and returns summary.json.
  nlohmann::json Close();

 private:
  EnvStep Current() const;
  Scenario s_;
  std::string dir_;
  std::unique_ptr<class EpisodeRunner> runner_;
};

/// True when the engine, camera, tracker and servo modules were all built in.
bool EpisodesAvailable();

/// The stable summary.json skeleton (every key present, numbers null): scenario, seed,
/// status, message, steps, controller, estimate_rmse_m{initial,final}, shape_rmse_m{initial,final},
/// tracking_rmse_m{mean,max}, time_to_threshold_s, time_to_converged_s, steps_to_threshold,
/// fps{tracking,servoing,total}, jacobian, jacobian_sigma_min{mean,min}, servo_seconds, wall_seconds
/// (results/README.md documents each).
nlohmann::json EmptySummary(const Scenario& scenario);

/// The scenario an episode runs, every default filled in: the engine's (object size,
/// resolution, stiffness, placement, sim.dt), the controller's options, the tracker's
/// (`tracking`). What scenario.resolved.yaml holds and `softbench resolve` prints. Throws
/// std::invalid_argument for a scenario the engine cannot build. The parsers-only build fills
/// the controller options only.
Scenario ResolveForRun(const Scenario& scenario);

/// Writes scenario.resolved.yaml and meta.json into out_dir (first thing an episode does).
void WriteEpisodeHeader(const Scenario& scenario, const std::string& out_dir);

/// Runs scripts/plot_<kind>.py on a results folder; warns (stderr) and returns false if
/// python3 or matplotlib is missing or the script fails. Never throws.
bool RunPlotScript(const std::string& kind, const std::string& dir);

}  // namespace sb::bench
