#include "softbench/baselines/twist_tools.h"

#include "softbench/common/check.h"

namespace sb::ctrl {

Vec3 RotationLog(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Vec6 PoseDelta(const Isometry3& from, const Isometry3& to) {
  Vec6 d;
  d << to.translation() - from.translation(), RotationLog(to.linear() * from.linear().transpose());
  return d;
}

double GainRamp(double t, double ramp) {
  if (ramp <= 0 || t >= ramp) return 1.0;
  return t > 0 ? t / ramp : 0.0;
}

Twist MaskTwist(const Twist& V, const std::vector<bool>& allowed) {
  SB_CHECK(allowed.size() == 6);
  Vec6 x = V.AsVector();
  for (int c = 0; c < 6; ++c)
    if (!allowed[c]) x(c) = 0.0;
  return Twist::FromVector(x);
}

Vec3 ClampNorm(const Vec3& a, double max_norm) {
  const double n = a.norm();
  return n > max_norm ? Vec3(a * (max_norm / n)) : a;
}

}  // namespace sb::ctrl
