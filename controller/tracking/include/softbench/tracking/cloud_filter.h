#pragma once
/// Step 1 of the tracking pipeline (paper §IV-A): keep the cloud points inside the bounding
/// box of the previous object shape p^c (enlarged by a margin), and thin them on a voxel grid
/// (one centroid per occupied voxel, like PCL's VoxelGrid). A hashed grid of our own: no PCL
/// conversions, no allocation once the buffers have grown to the working size.
#include <cstdint>
#include <string>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

namespace sb::tracking {

struct CloudFilterOptions {
  double margin = 0.01;  ///< crop-box enlargement per side [m] (paper: 1 cm).
  double voxel = 0.005;  ///< voxel edge [m] (paper: 5 mm); 0 disables the voxel grid.
  void Validate(const std::string& prefix = "filter") const;
};

/// A pixel rectangle [u0, u1) × [v0, v1) of an organised cloud.
struct PixelRoi {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
};

/// The image rectangle that contains the projection of `box_W` for a camera at X_WC, clamped
/// to the image; the full image if any box corner is behind the near plane.
PixelRoi ProjectBox(const Aabb& box_W, const Isometry3& X_WC, const CameraIntrinsics& K);

class CloudFilter {
 public:
  /// Crops `cloud_W` to `box_W` (already enlarged by the caller) and voxelises at `voxel` [m]
  /// (0: no voxel grid). Non-finite points are skipped. If `roi` is given and the cloud is
  /// organised, only the pixels of the ROI are visited (the cheap path for full frames).
  /// Output: the first `return value` columns of *out (resized only when too small).
  int Apply(const PointCloud& cloud_W, const Aabb& box_W, double voxel, Points* out, const PixelRoi* roi = nullptr);

 /// Boxes of at most this many voxels use a dense table (8 bytes per voxel, kept across
  /// calls: at most 8 MB), larger ones a hash; the outputs are the same.
  static constexpr double kDenseVoxels = 1 << 20;

 private:
  int VoxelizeHashed(const Points& P, const Vec3& lo, double inv, Points* out);
  int VoxelizeDense(const Points& P, const Vec3& lo, double inv, int64_t nx, int64_t ny, int64_t cells, Points* out);
  std::vector<int> in_box_;
  std::vector<int64_t> dense_;  // per voxel: epoch << 32 | output slot
  int64_t epoch_ = 0;
  std::vector<int64_t> keys_;
  std::vector<int> slot_out_;
  std::vector<int> counts_;
};

/// Pure-function form of CloudFilter::Apply (allocates): returns the filtered points.
Points CropAndVoxelize(const PointCloud& cloud_W, const Aabb& box_W, double voxel);

}  // namespace sb::tracking
