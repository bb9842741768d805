#include "softbench/render/back_projection.h"

#include <algorithm>
#include <limits>

#include "softbench/common/check.h"

namespace sb::render {

void BackProjector::Prepare(const DepthImage& depth, const CameraIntrinsics& K) {
  if (depth.width != K.width) InvalidArgument("depth.width", depth.width, "must equal camera.width = " + std::to_string(K.width));
  if (depth.height != K.height)
    InvalidArgument("depth.height", depth.height, "must equal camera.height = " + std::to_string(K.height));
  SB_CHECK(depth.z.size() == static_cast<std::size_t>(depth.width) * depth.height);
  if (have_rays_ && k_.width == K.width && k_.height == K.height && k_.fx == K.fx && k_.fy == K.fy &&
      k_.cx == K.cx && k_.cy == K.cy)
    return;
  K.Validate();
  k_ = K;
  rx_.resize(K.width);
  ry_.resize(K.height);
  for (int u = 0; u < K.width; ++u) rx_[u] = (u - K.cx) / K.fx;
  for (int v = 0; v < K.height; ++v) ry_[v] = (v - K.cy) / K.fy;
  have_rays_ = true;
}

void BackProjector::ToOrganised(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC,
                                PointCloud* out) {
  SB_CHECK(out != nullptr);
  Prepare(depth, K);
  const int W = depth.width, H = depth.height;
  out->p_W.resize(3, static_cast<Eigen::Index>(W) * H);
  out->width = W;
  out->height = H;
  const Mat3 R = X_WC.linear();
  const Vec3 t = X_WC.translation();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double* o = out->p_W.data();
  for (int v = 0; v < H; ++v) {
    // p_W = Z·(R·ray) + t with R·ray = Rx·rx + (Ry·ry + Rz): precompute the row part.
    const Vec3 row = R.col(1) * ry_[v] + R.col(2);
    const float* zr = depth.z.data() + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u, o += 3) {
      const double Z = zr[u];
      if (Z > 0) {
        const Vec3 p = Z * (R.col(0) * rx_[u] + row) + t;
        o[0] = p.x();
        o[1] = p.y();
        o[2] = p.z();
      } else {
        o[0] = o[1] = o[2] = nan;
      }
    }
  }
}

void BackProjector::ToUnorganised(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC,
                                  PointCloud* out, std::span<const std::uint16_t> keep_ids) {
  SB_CHECK(out != nullptr);
  Prepare(depth, K);
  const bool filter = !keep_ids.empty();
  if (filter && !depth.HasIds())
    InvalidArgument("keep_ids", keep_ids.size(), "needs a depth image rendered with ids (want_ids = true)");
  // Lookup table for the id filter: O(1) per pixel.
  if (filter) {
    keep_.assign(65536, 0);  // no reallocation after the first call
    for (auto id : keep_ids) keep_[id] = 1;
  }
  const std::uint8_t* keep = keep_.data();
  const int W = depth.width, H = depth.height;
  auto valid = [&](std::size_t k) { return depth.z[k] > 0.f && (!filter || keep[depth.id[k]]); };
  Eigen::Index n = 0;
  for (std::size_t k = 0; k < depth.z.size(); ++k) n += valid(k);
  out->p_W.resize(3, n);
  out->width = out->height = 0;
  const Mat3 R = X_WC.linear();
  const Vec3 t = X_WC.translation();
  double* o = out->p_W.data();
  for (int v = 0; v < H; ++v) {
    const Vec3 row = R.col(1) * ry_[v] + R.col(2);
    for (int u = 0; u < W; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * W + u;
      if (!valid(k)) continue;
      const Vec3 p = double(depth.z[k]) * (R.col(0) * rx_[u] + row) + t;
      o[0] = p.x();
      o[1] = p.y();
      o[2] = p.z();
      o += 3;
    }
  }
}

PointCloud DepthToOrganisedCloud(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC) {
  BackProjector bp;
  PointCloud c;
  bp.ToOrganised(depth, K, X_WC, &c);
  return c;
}

PointCloud DepthToCloud(const DepthImage& depth, const CameraIntrinsics& K, const Isometry3& X_WC,
                        std::span<const std::uint16_t> keep_ids) {
  BackProjector bp;
  PointCloud c;
  bp.ToUnorganised(depth, K, X_WC, &c, keep_ids);
  return c;
}

}  // namespace sb::render
