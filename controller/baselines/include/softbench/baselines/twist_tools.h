#pragma once
/// Small SE(3) functions shared by the baseline controllers, in the Twist convention of
/// softbench/common/geometry.h (v of the gripper origin and ω, both in the world frame W, [v; ω]).
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::ctrl {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// The displacement from pose `from` to pose `to` as a twist·time [m; rad]:
///   [o_to − o_from ;  log(R_to R_fromᵀ)]   (rotation vector in W).
/// It is the exact inverse of IntegrateTwist: IntegrateTwist(from, Twist::FromVector(d / dt), dt)
/// = to for d = PoseDelta(from, to) (rotation angles below π).
Vec6 PoseDelta(const Isometry3& from, const Isometry3& to);

/// Rotation vector of R (axis · angle, angle in [0, π]) [rad].
Vec3 RotationLog(const Mat3& R);

/// Gain ramp factor in [0, 1]: t / ramp, 1 once t >= ramp (and always for ramp <= 0).
/// Starting at zero avoids a velocity step on the first servo frame [s].
double GainRamp(double t, double ramp);

/// Zeroes the components [vx vy vz wx wy wz] that `allowed` (size 6) forbids.
Twist MaskTwist(const Twist& V, const std::vector<bool>& allowed);

/// Scales a to norm `max_norm` if it is longer (direction kept); max_norm > 0.
Vec3 ClampNorm(const Vec3& a, double max_norm);

}  // namespace sb::ctrl
