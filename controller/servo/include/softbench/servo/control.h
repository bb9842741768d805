#pragma once
/// Control law of paper §V-B (eq. 25–29), as a pure function:
///     e_s = s^c_s − s*_s,     v_p = −K J_sp⁺ e_s,
/// J_sp⁺ a damped (Tikhonov) and SVD-thresholded pseudo-inverse of J_sp restricted to the
/// unmasked DOFs, K = diag(k_v per linear DOF, k_w per angular DOF) × ramp(t), then
/// per-gripper saturation of |v| and |w|.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::servo {

/// Which twist DOFs a gripper may use.
enum class ActionMask {
  kFull,         ///< v and w (6 DOF).
  kTranslation,  ///< v only (w = 0 exactly).
  kPlanar,       ///< v in the plane ⟂ `plane_normal`, w along it (3 DOF; vx, vy, ωz for normal z).
};
const char* ToString(ActionMask m);
ActionMask ActionMaskFromString(const std::string& s);  ///< "full" | "translation" | "planar"; throws.

struct ControlOptions {
  double gain = 1.0;               ///< k_p [1/s] (scalar gain, eq. 29). Must be > 0.
  double gain_rotation = -1.0;     ///< k_w [1/s] for angular DOFs; < 0: same as `gain`.
  double ramp_time = 0.0;          ///< gain ramps linearly from 0 to full over this time [s]; 0 = off.
  /// Per-component scale of the gain, (vx, vy, vz, ωx, ωy, ωz) in the world frame, the same for
  /// every gripper: K = diag(k_v a_1, k_v a_2, k_v a_3, k_w a_4, k_w a_5, k_w a_6), the paper's
  /// diagonal gain matrix in place of the scalar k_p (§V-B) [-]. Each in [0, 100], at least one
  /// > 0. Applied before saturation; with a non-full mask the scaled twist is projected back
  /// onto the mask's DOFs (exact for the axis-aligned masks). All ones = the scalar gain, bit
  /// for bit.
  std::array<double, 6> axis_gains = {1, 1, 1, 1, 1, 1};
  double damping = 1e-3;           ///< Tikhonov λ: σ/(σ² + λ²) [same units as J_sp].
  double rcond = 1e-6;             ///< singular values below rcond·σ_max are dropped [-].
  /// Jacobian counts as singular (status) when σ_min/σ_max < this [-].
  double singular_rcond = 1e-4;
  double max_linear_speed = 0.05;  ///< per gripper |v| cap [m/s]; <= 0 disables.
  double max_angular_speed = 0.5;  ///< per gripper |w| cap [rad/s]; <= 0 disables.
  ActionMask mask = ActionMask::kFull;
  Vec3 plane_normal = Vec3::UnitZ();  ///< for kPlanar (normalised internally).
  /// Throws std::invalid_argument naming the field, e.g. "servo.control.gain = -1: must be > 0".
  void Validate(const std::string& prefix = "servo.control") const;
};

struct ControlCommand {
  std::vector<Twist> twists;     ///< one per gripper, world frame (the Twist convention).
  bool singular = false;         ///< σ_min/σ_max of the masked J_sp below singular_rcond.
  bool saturated = false;        ///< some gripper hit a speed cap.
  double sigma_min = 0.0, sigma_max = 0.0;  ///< of the masked J_sp.
};

/// J_sp: 3 n_s × 6 m; e_s: 3 n_s (servoed order); time_since_start [s] for the ramp.
/// Non-finite J_sp or e_s → zero twists (and singular = true). Output always finite.
ControlCommand ComputeCommand(const Eigen::MatrixXd& J_sp, const Eigen::VectorXd& e_s, double time_since_start,
                              const ControlOptions& options);

/// The masked DOF basis of one gripper: 6 × k (k = 6, 3, 3), orthonormal columns;
/// twist = T · reduced coordinates.
Eigen::MatrixXd MaskBasis(ActionMask mask, const Vec3& plane_normal);

/// Damped, thresholded pseudo-inverse of A (cols × rows).
Eigen::MatrixXd DampedPseudoInverse(const Eigen::MatrixXd& A, double damping, double rcond);

}  // namespace sb::servo
