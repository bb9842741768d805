#pragma once
/// Stateful shape-servo controller: Jacobian (by name) + control law + stop criteria.
/// Per step: e_s = s^c_s − s*_s, J_sp at s^c, v_p = −K J_sp⁺ e_s (control.h).
#include <deque>
#include <memory>
#include <string>

#include "softbench/servo/control.h"
#include "softbench/servo/jacobian.h"

namespace sb::servo {

enum class ServoStatus {
  kOk,         ///< servoing.
  kConverged,  ///< lattice RMSE over the servoed nodes below converged_rmse (command still output).
  kStalled,    ///< RMSE fell by less than stall_min_progress (relative) over the stall window
               ///< (ServoOptions::StallWindow()), counted from the end of the gain ramp.
  kSingular,   ///< Jacobian singular/failed; command bounded and finite (possibly zero).
  kNonFinite,  ///< NaN/Inf in s^c, target or gripper poses; command is zero.
};
const char* ToString(ServoStatus s);

struct ServoOptions {
  ControlOptions control;
  std::string jacobian = "exact";  ///< MakeJacobian name.
  JacobianOptions jacobian_options;
  double converged_rmse = 0.005;    ///< [m]
  /// No-progress ("stall") rule. The window opens when the gain ramp has ended (while the gain
  /// rises the error barely moves by design) and lasts StallWindow() =
  /// max(stall_window, stall_time_constants / k) with k = min(gain, gain_rotation) the slowest
  /// gain of the law: for e(t) = e0·exp(−k t) the error falls by 1 − exp(−stall_time_constants)
  /// (95 % for 3) over the window, so a rise of less than stall_min_progress is no progress at
  /// any gain. At k = 1/s and the defaults the window is 3 s; at k = 0.1/s it is 30 s.
  double stall_window = 3.0;        ///< lower bound of the window [s]
  double stall_time_constants = 3.0;  ///< window in control time constants 1/k [-]
  double stall_min_progress = 0.02; ///< required relative RMSE decrease over the window [-]
  /// The stall window [s] (see stall_window).
  double StallWindow() const;
  /// Recompute the Jacobian every this many steps (1 = every step, as in the paper); between
  /// recomputations the last J_sp is reused (cheap steps for high-rate loops).
  int jacobian_every = 1;
  void Validate(const std::string& prefix = "servo") const;
};

/// Lattice RMSE over `nodes`: sqrt(mean_i |s_i − t_i|²) [m].
double LatticeRmse(const Points& s, const Points& target, const std::vector<int>& nodes);

struct ServoInput {
  const Points* s = nullptr;                    ///< s^c, 3×nl [m].
  const lattice::Rotations* R = nullptr;        ///< tracker rotations at s^c (nullptr: computed).
  std::vector<Isometry3> X_WG;                  ///< gripper poses, one per gripper.
  const Points* target = nullptr;               ///< s*, 3×nl (only servoed columns are used) [m].
  double time = 0.0;                            ///< [s], for the gain ramp and the stall window.
};

struct ServoResult {
  ServoStatus status = ServoStatus::kOk;
  std::vector<Twist> twists;  ///< one per gripper, world frame.
  double rmse = 0.0;          ///< servoed-node lattice RMSE [m].
  JacobianStatus jacobian_status = JacobianStatus::kOk;
  double jacobian_ms = 0.0;
  double sigma_min = 0.0;     ///< of the masked J_sp.
  bool saturated = false;
  std::string Report() const;  ///< "ok: rmse 12.3 mm, jac exact ok 0.4 ms, sigma 3.1e-02, |v| 0.021 m/s"
};

class ShapeServo {
 public:
  /// Validates options; builds the named Jacobian (for "exact" only J_sp is formed).
  ShapeServo(const lattice::LatticeModel& model, NodePartition partition, ServoOptions options);
  /// With a caller-supplied provider (e.g. the bench's "sim").
  ShapeServo(const lattice::LatticeModel& model, NodePartition partition, ServoOptions options,
             std::unique_ptr<JacobianProvider> jacobian);

  ServoResult Step(const ServoInput& in);
  /// Restarts the ramp clock and the stall history (call on a target switch).
  void Reset();

  const NodePartition& Partition() const { return p_; }
  const ServoOptions& Options() const { return opt_; }
  JacobianProvider& Jacobian() { return *jac_; }
  /// The Jacobian the last Step() used (empty before the first step).
  const JacobianResult& LastJacobian() const { return last_J_; }

 private:
  const lattice::LatticeModel* model_;
  NodePartition p_;
  ServoOptions opt_;
  std::unique_ptr<JacobianProvider> jac_;
  bool started_ = false;
  double t0_ = 0.0;  // first Step() since construction / Reset(): the ramp's clock
  std::deque<std::pair<double, double>> history_;  // (time, rmse)
  long steps_ = 0;
  JacobianResult last_J_;
};

}  // namespace sb::servo
