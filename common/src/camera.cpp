#include "softbench/common/camera.h"

#include <cmath>

#include "softbench/common/check.h"

namespace sb {

CameraIntrinsics CameraIntrinsics::D435_424x240() { return CameraIntrinsics{}; }

CameraIntrinsics CameraIntrinsics::D435_848x480() {
  CameraIntrinsics k;
  k.width = 848;
  k.height = 480;
  k.fx = k.fy = 424.230;
  k.cx = 423.430;
  k.cy = 236.360;
  return k;
}

void CameraIntrinsics::Validate(const std::string& p) const {
  if (width <= 0) InvalidArgument(p + ".width", width, "must be > 0 [px]");
  if (height <= 0) InvalidArgument(p + ".height", height, "must be > 0 [px]");
  if (!(fx > 0) || !std::isfinite(fx)) InvalidArgument(p + ".fx", fx, "must be finite and > 0 [px]");
  if (!(fy > 0) || !std::isfinite(fy)) InvalidArgument(p + ".fy", fy, "must be finite and > 0 [px]");
  if (!std::isfinite(cx)) InvalidArgument(p + ".cx", cx, "must be finite [px]");
  if (!std::isfinite(cy)) InvalidArgument(p + ".cy", cy, "must be finite [px]");
  if (!(near > 0)) InvalidArgument(p + ".near", near, "must be > 0 [m]");
  if (!(far > near) || !std::isfinite(far)) InvalidArgument(p + ".far", far, "must be finite and > near [m]");
}

Isometry3 LookAt(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W) {
  const Vec3 z = (target_W - eye_W).normalized();  // optical axis
  Vec3 x = (-up_W).cross(z);                        // image right, so that y = z × x ≈ −up
  SB_CHECK_MSG(x.norm() > 1e-9, "LookAt: view direction parallel to up");
  x.normalize();
  const Vec3 y = z.cross(x);
  Isometry3 X_WC = Isometry3::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye_W;
  return X_WC;
}

}  // namespace sb
