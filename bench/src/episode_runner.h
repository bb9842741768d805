#pragma once
// One episode (paper §VI-A): rest → grasp → desired path (the controller records its target,
// the bench the true desired surface) → initial path (re-grasp if asked) → servo. The runner
// owns the loop sim → camera → controller → sim and the scoring; it never looks inside the
// controller (except for the `jacobians` study's probe, which reads the arap controller).
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "episode_scene.h"
#include "recording_writer.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/figures.h"
#include "softbench/controller/controller.h"
#include "steps_table.h"

namespace sb::bench {

/// An expected way for an episode to end early: the status and its message.
struct EpisodeError : std::runtime_error {
  std::string status;
  EpisodeError(std::string st, const std::string& msg) : std::runtime_error(msg), status(std::move(st)) {}
};

class EpisodeRunner {
 public:
  /// controller: null = driven from outside (Env): no Observe/Act calls, twists given to ServoFrame.
  EpisodeRunner(const Scenario& s, std::string dir, EpisodeOptions eo, std::unique_ptr<ctrl::Controller> controller);

  /// The whole episode; returns summary.json (also written when dir is non-empty).
  nlohmann::json Run();

  // Step-wise use (Env). Start runs every phase up to the servo start; ServoFrame runs one
  // servo frame (with `twists`, or the controller's Act when null) and returns false once the
  // episode has ended (Status() says how). Both throw EpisodeError for an early end.
  void Start();
  bool ServoFrame(const std::vector<Twist>* twists);
  /// Ends the episode: summary, steps.csv, figures, plots (files only when dir is non-empty).
  nlohmann::json Finish();
  /// Records an early end caught by the caller.
  void Fail(const std::string& status, const std::string& message);

  const std::string& Status() const { return status_; }
  bool Ended() const { return ended_; }
  const ctrl::EpisodeInfo& Info() const { return info_; }
  /// The last frame's observation data (cloud, depth image, gripper poses, time, phase).
  const ctrl::Observation& LastObservation() const { return last_obs_; }
  /// The true shape RMSE after the last frame [m] (NaN before the desired shape).
  double LastShapeRmse() const;

 private:
  using Clock = std::chrono::steady_clock;
  void Setup();
  void DesiredPhase();
  void InitialPhase();
  void ServoStart();
  void Grasp(bool regrasp);
  void Frame(const std::vector<Twist>& twists, StepRow* row);
  void Hold(double seconds, const std::string& phase);
  void RunPath(const PathSpec& p, const std::string& phase);
  std::string Who() const;
  template <class F>
  auto Call(F&& f) -> decltype(f());
  std::vector<Twist> CheckedTwists(const ctrl::Action& a) const;
  void Probe();
  bool TimedOut() const;
  std::string TimeoutMessage() const;
  ShapeSnapshot Snapshot() const;
  void WriteFigures();
  void End(const std::string& status, const std::string& message);

  Scenario s_;
  std::string dir_;
  EpisodeOptions eo_;
  std::unique_ptr<ctrl::Controller> ctrl_;
  std::string ctrl_name_;
  std::optional<RecordingWriter> recording_;  // EpisodeOptions::recording_dir
  std::optional<Scene> scene_;
  ctrl::EpisodeInfo info_;
  StepsTable steps_;
  nlohmann::json summary_;

  // The current frame.
  ctrl::Observation last_obs_;
  PointCloud no_points_;
  double time_ = 0, phase_time_ = 0;
  std::uint64_t frame_ = 0;
  int lost_frames_ = 0;
  std::string lost_reason_;
  double last_estimate_ = NAN;
  Points truth_, truth_star_;
  bool have_star_ = false;
  std::vector<int> region_points_;

  // The servo phase.
  bool in_servo_ = false, ended_ = false;
  int servo_steps_ = 0, max_steps_ = 0;
  double t_servo0_ = 0;
  double initial_estimate_ = NAN, initial_shape_ = NAN, last_shape_ = NAN, last_estimate_scored_ = NAN;
  std::string status_ = "running", message_;
  double first_crossing_ = NAN, band_start_ = NAN;  // servo time [s] of the first / current crossing
  bool stopped_ = false;                           // the controller reported done
  double stopped_at_ = NAN;
  std::string stopped_reason_;

  Clock::time_point t_start_ = Clock::now();
  ShapeFigureInputs fig_;
  std::vector<double> tracking_rmse_, observe_ms_, act_ms_;
  std::vector<std::pair<std::string, std::vector<double>>> diag_values_;  // for summary statistics
};

}  // namespace sb::bench
