#include "softbench/common/geometry.h"

#include <cmath>

namespace sb {

Isometry3 IntegrateTwist(const Isometry3& X_WG, const Twist& V_WG, double dt) {
  Isometry3 out = X_WG;
  out.translation() += V_WG.v * dt;
  const Vec3 rotvec = V_WG.w * dt;
  const double angle = rotvec.norm();
  if (angle > 0.0) {
    const Mat3 dR = Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
    out.linear() = dR * X_WG.linear();
  }
  return out;
}

PointCloud DropInvalid(const PointCloud& cloud) {
  PointCloud out;
  Eigen::Index n = 0;
  for (Eigen::Index k = 0; k < cloud.p_W.cols(); ++k) n += cloud.p_W.col(k).allFinite() ? 1 : 0;
  out.p_W.resize(3, n);
  Eigen::Index j = 0;
  for (Eigen::Index k = 0; k < cloud.p_W.cols(); ++k)
    if (cloud.p_W.col(k).allFinite()) out.p_W.col(j++) = cloud.p_W.col(k);
  return out;
}

Aabb BoundingBox(const Points& P) {
  Aabb box;
  for (Eigen::Index k = 0; k < P.cols(); ++k) {
    if (!P.col(k).allFinite()) continue;
    box.min = box.min.cwiseMin(P.col(k));
    box.max = box.max.cwiseMax(P.col(k));
  }
  return box;
}

}  // namespace sb
