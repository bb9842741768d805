#pragma once
/// `adaptive`: model-free shape servoing with a deformation Jacobian estimated online — the
/// adaptive deformation Jacobian of Navarro-Alarcon et al. (IEEE T-RO 2016) initialised from
/// the diminishing-rigidity model of Berenson (IROS 2013), as in the smmap line of work.
///
/// Features: K = `features` points of the object, chosen once by farthest-point sampling of
/// EpisodeInfo::rest_cloud restricted to EpisodeInfo::region (deterministic, feature_sampling.h).
/// Their current positions come from a PointTracker (tracked_points.h), by default the ARAP
/// tracker of controller/tracking on a lattice built from rest_cloud: it gives every rest
/// point a position each frame, so the features keep their identity on a noisy, partial cloud.
/// The desired positions s* are the tracked features at OnDesiredShape.
///
/// Jacobian J (3K × 6G, feature_jacobian.h), at OnServoStart:
///   init "rigidity": the diminishing-rigidity model, weights exp(−rigidity · d) with d the rest
///     distance of a feature to the points its gripper holds (the latest grasp);
///   init "explore": the same, then an exploratory motion at the start of the servo phase —
///     per allowed component of each gripper, out by explore_distance [m] (translations) or
///     explore_angle [rad] (rotations) at half the speed cap and back — sets each explored
///     column from the measured secants (Broyden, rate 1 out, 0.5 back: the mean of the two).
/// Online: Broyden's update with rate `broyden_rate` from the feature motion Δs and the
///   gripper motion Δq since the last update, once |Δq| >= min_step (the secant then spans
///   several frames when the grippers move slowly). Δq is measured from the observed poses
///   (twist_tools.h PoseDelta, the exact inverse of IntegrateTwist): the applied twist·dt
///   when the grippers follow the command, and still right where the bench masks a component
///   or a gripper lags. Frames the tracker lost are skipped (the secant waits for the next).
/// Control: q̇ = −k(t) J_a⁺ (s − s*), damped least squares over the allowed components only
///   (EpisodeInfo::allowed), k(t) = gain · ramp over `ramp` s from the end of exploration;
///   the stacked command is scaled down as a whole, keeping its direction, until every
///   gripper is within max_linear_speed and max_angular_speed.
/// Done: the feature RMSE stays below EpisodeInfo::threshold for 1 s, or it stalls — it fell
///   by less than stall_progress (relative) over the last stall_window seconds of control
///   (tested once ramp + stall_window seconds of control have passed).
/// Report::estimate = the feature RMSE [m] after OnDesiredShape. The feature RMSE is not the
/// bench's metric (all region points, true shape): few features and tracking error make the
/// two differ.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "softbench/baselines/options.h"
#include "softbench/baselines/tracked_points.h"
#include "softbench/controller/controller.h"

namespace sb::ctrl {

struct AdaptiveOptions {
  /// Feature-error gain k [1/s], > 0: the shipped tasks' servo.gain, 1 (at 0.5 T2.1 stalled at 10 mm
  /// true within the ci 12 s; at 1 T2.1 and T3.1 converge, seeds 1-3).
  double gain = 1.0;
  double ramp = 1.0;  ///< k ramps linearly from 0 over this time [s]; 0 = no ramp
  /// Tikhonov λ of the least-squares step [units of J: 1 on translation columns, m on rotation ones].
  double damping = 1e-3;
  double broyden_rate = 0.1;       ///< Broyden step α in [0, 1] (0: J stays at its initial guess) [-]
  int features = 24;               ///< K feature points
  double max_linear_speed = 0.05;  ///< per-gripper |v| cap [m/s]
  double max_angular_speed = 0.5;  ///< per-gripper |ω| cap [rad/s]
  double rigidity = 20;            ///< diminishing-rigidity decay k [1/m]
  std::string init = "rigidity";   ///< "rigidity" | "explore" (see above)
  double explore_distance = 0.01;  ///< translation pulse of init "explore" [m]
  double explore_angle = 0.1;      ///< rotation pulse of init "explore" [rad]
  /// Broyden waits until the grippers moved this far since its last update, |Δq| [m, rad]:
  /// a longer secant averages the feature noise. Measured: synthetic features with 0.3 mm
  /// noise stalled at 4.7 mm with 0.2 mm steps and converged with 2–5 mm; on the engine's
  /// tracked paper (test_baselines_engine) 2 mm wandered (4 -> 6 mm true), 5 mm converged
  /// (4.3 mm); 10 mm learned too slowly to fix a guess 120° off on the synthetic test.
  double min_step = 5e-3;
  double stall_window = 3.0;     ///< stall test window [s]
  double stall_progress = 0.02;  ///< relative RMSE decrease the window must show [-]
  bool operator==(const AdaptiveOptions&) const = default;
};

/// The options as the bench's registry lists them (key, default text, help, range).
std::vector<OptionInfo> AdaptiveOptionInfo();
/// Defaults overridden by the given keys (the constructor checks the same ranges); throws
/// std::invalid_argument "controller.options.<key> = <value>: <expected>".
AdaptiveOptions ParseAdaptiveOptions(const std::map<std::string, std::string>& kv);

class AdaptiveController final : public Controller {
 public:
  /// points: the feature source; null = the ARAP tracker (MakeArapPointTracker).
  explicit AdaptiveController(const AdaptiveOptions& options = {}, std::unique_ptr<PointTracker> points = nullptr);

  /// Throws std::invalid_argument for an empty rest_cloud, a region index out of range or
  /// a rest cloud the tracker cannot model.
  void Begin(const EpisodeInfo& info) override;
  void OnGrasp(const Grasp& grasp) override;
  Report Observe(const Observation& frame) override;
  void OnDesiredShape() override;
  /// Builds the initial Jacobian. Throws std::logic_error before OnDesiredShape.
  void OnServoStart() override;
  Action Act(double time) override;

  const Points* ObjectEstimate() const override { return &points_->Estimate(); }
  /// The feature points (nodes, no edges).
  Drawing Draw() const override;

  // For tests and figures.
  const std::vector<int>& FeatureIndices() const { return feature_idx_; }
  const Eigen::MatrixXd& Jacobian() const { return J_; }
  int BroydenUpdates() const { return broyden_updates_; }
  bool Exploring() const { return explore_index_ < explore_.size(); }

 private:
  struct Pulse {
    int gripper, component;  // component 0..5 of [v; ω]
  };
  Points Features() const;  // current feature positions (3×K)
  double FeatureRmse() const;
  Eigen::VectorXd PoseStep(const std::vector<Isometry3>& from) const;  // 6G, from -> X_WG_
  // Exploration command for this frame; updates J at the pulse ends.
  std::vector<Twist> Explore();
  std::optional<std::string> StopReason(double t, double rmse);

  AdaptiveOptions opt_;
  std::unique_ptr<PointTracker> points_;
  EpisodeInfo info_;
  Grasp grasp_;
  std::vector<int> feature_idx_;
  Points features_rest_, s_star_;
  bool have_target_ = false, servo_ = false;
  std::vector<Isometry3> X_WG_;  // the last observation's poses
  Eigen::MatrixXd J_;
  int broyden_updates_ = 0;
  // Broyden anchor: features and poses at the last update (or servo start).
  Points anchor_s_;
  std::vector<Isometry3> anchor_X_;
  // Exploration.
  std::vector<Pulse> explore_;
  size_t explore_index_ = 0;
  int explore_frame_ = 0, explore_legs_ = 1;
  Points pulse_s_;
  std::vector<Isometry3> pulse_X_;
  // Stop rule.
  double control_start_ = -1;  // servo time exploration ended [s]
  double below_since_ = -1;
  std::vector<std::pair<double, double>> history_;  // (servo time, feature RMSE) of control frames
};

std::unique_ptr<Controller> MakeAdaptive(const AdaptiveOptions& options);

}  // namespace sb::ctrl
