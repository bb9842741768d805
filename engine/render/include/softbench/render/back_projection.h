#pragma once
/// Depth image → point cloud in the world frame.
#include <cstdint>
#include <span>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"
#include "softbench/render/depth_image.h"

namespace sb::render {

/// Back-projects with precomputed rays: p_C = Z·((u − cx)/fx, (v − cy)/fy, 1), p_W = X_WC·p_C.
/// Keeps its ray tables between calls (rebuilt only when K changes).
class BackProjector {
 public:
  /// Organised: out->width = depth.width, out->height = depth.height, column k = pixel
  /// (k % width, k / width), NaN where z = 0. Throws std::invalid_argument if K does not match
  /// the image size.
  void ToOrganised(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC, PointCloud* out);

  /// Unorganised: only valid pixels, in pixel order, width = height = 0. If `keep_ids` is not
  /// empty, keeps only pixels whose DepthImage::id is in it (requires ids: else throws
  /// std::invalid_argument), e.g. the object without grippers and table.
  void ToUnorganised(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC, PointCloud* out,
                     std::span<const std::uint16_t> keep_ids = {});

 private:
  void Prepare(const DepthImage& depth, const CameraIntrinsics& K);
  CameraIntrinsics k_{};
  bool have_rays_ = false;
  std::vector<double> rx_, ry_;
  std::vector<std::uint8_t> keep_;  // id filter lookup (65536 entries), reused
};

/// Pure-function forms.
PointCloud DepthToOrganisedCloud(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC);
PointCloud DepthToCloud(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC,
                        std::span<const std::uint16_t> keep_ids = {});

}  // namespace sb::render
