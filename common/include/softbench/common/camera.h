#pragma once
/// Pinhole camera intrinsics and pose functions (shared by the renderer, the tracker's
/// visibility test and the bench).
/// Convention: OpenCV / librealsense. Camera frame C: x right, y down, z forward (optical axis).
/// Pixel (0,0) is the *centre* of the top-left pixel; u = fx·X/Z + cx, v = fy·Y/Z + cy.
#include "softbench/common/geometry.h"

namespace sb {

struct CameraIntrinsics {
  int width = 424;         ///< [px]
  int height = 240;        ///< [px]
  double fx = 212.115;     ///< [px]
  double fy = 212.115;     ///< [px]
  double cx = 211.465;     ///< [px]
  double cy = 117.930;     ///< [px]
  double near = 0.1;       ///< near clip [m]
  double far = 10.0;       ///< far clip [m]

  /// D435 depth stream 424×240 (default above). Source: `rs-enumerate-devices -c` of one
  /// real D435 (realsense-ros issue #2788); HFOV 89.97°. See docs/camera.md.
  static CameraIntrinsics D435_424x240();
  /// D435 depth stream 848×480: fx = fy = 424.230, cx = 423.430, cy = 236.360 (same source;
  /// the 16:9 modes are exact scalings: f' = s·f, c' = s·(c + 0.5) − 0.5).
  static CameraIntrinsics D435_848x480();

  /// Throws std::invalid_argument naming the field ("<prefix>.fx = -1: must be > 0").
  void Validate(const std::string& prefix = "camera") const;

  /// Projects a camera-frame point (Z > 0) to pixel coordinates (u, v).
  Eigen::Vector2d Project(const Vec3& p_C) const { return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy}; }
};

/// Camera pose X_WC looking from eye_W at target_W. `up_W` is the world direction that
/// should appear as "up" in the image (i.e. −y of the camera). Precondition: eye ≠ target and
/// (target − eye) not parallel to up.
Isometry3 LookAt(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W = Vec3::UnitY());

}  // namespace sb
