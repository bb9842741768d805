#include "softbench/tracking/cloud_filter.h"

#include <algorithm>
#include <cmath>

#include "softbench/common/check.h"

namespace sb::tracking {
namespace {

struct Voxel {
  int64_t ix, iy, iz;
};

// Voxel coordinates of p in the box from lo (p inside the box: truncation is floor there).
template <class P>
Voxel VoxelOf(const P& p, const Vec3& lo, double inv) {
  return {static_cast<int64_t>((p.x() - lo.x()) * inv), static_cast<int64_t>((p.y() - lo.y()) * inv),
          static_cast<int64_t>((p.z() - lo.z()) * inv)};
}

}  // namespace

void CloudFilterOptions::Validate(const std::string& prefix) const {
  if (!std::isfinite(margin) || margin < 0) InvalidArgument(prefix + ".margin", margin, "must be finite and >= 0 [m]");
  if (!std::isfinite(voxel) || voxel < 0) InvalidArgument(prefix + ".voxel", voxel, "must be finite and >= 0 [m] (0 disables)");
}

PixelRoi ProjectBox(const Aabb& box_W, const Isometry3& X_WC, const CameraIntrinsics& K) {
  PixelRoi full{0, K.width, 0, K.height};
  if (box_W.IsEmpty()) return {0, 0, 0, 0};
  const Isometry3 X_CW = X_WC.inverse();
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p_W((c & 1) ? box_W.max.x() : box_W.min.x(), (c & 2) ? box_W.max.y() : box_W.min.y(),
                   (c & 4) ? box_W.max.z() : box_W.min.z());
    const Vec3 p_C = X_CW * p_W;
    if (!(p_C.z() > K.near)) return full;  // a corner behind the camera: the projection is unbounded
    const Eigen::Vector2d uv = K.Project(p_C);
    umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x());
    vmin = std::min(vmin, uv.y()), vmax = std::max(vmax, uv.y());
  }
  // The projection of a convex box is the hull of its corners' projections; pixel k covers
  // [k − 0.5, k + 0.5], so round outwards.
  PixelRoi r;
  r.u0 = std::clamp(static_cast<int>(std::floor(umin)), 0, K.width);
  r.u1 = std::clamp(static_cast<int>(std::ceil(umax)) + 1, 0, K.width);
  r.v0 = std::clamp(static_cast<int>(std::floor(vmin)), 0, K.height);
  r.v1 = std::clamp(static_cast<int>(std::ceil(vmax)) + 1, 0, K.height);
  if (r.u1 < r.u0) r.u1 = r.u0;
  if (r.v1 < r.v0) r.v1 = r.v0;
  return r;
}

int CloudFilter::Apply(const PointCloud& cloud_W, const Aabb& box_W, double voxel, Points* out, const PixelRoi* roi) {
  SB_CHECK(out != nullptr);
  const Points& P = cloud_W.p_W;
  in_box_.clear();
  if (box_W.IsEmpty()) return 0;
  const Vec3 lo = box_W.min, hi = box_W.max;
  auto visit = [&](int k) {
    const double x = P(0, k), y = P(1, k), z = P(2, k);
    // NaN compares false, so invalid pixels drop out here too.
    if (x >= lo.x() && x <= hi.x() && y >= lo.y() && y <= hi.y() && z >= lo.z() && z <= hi.z()) in_box_.push_back(k);
  };
  if (roi != nullptr && cloud_W.IsOrganised()) {
    const int w = cloud_W.width;
    for (int v = std::max(0, roi->v0); v < std::min(cloud_W.height, roi->v1); ++v)
      for (int u = std::max(0, roi->u0); u < std::min(w, roi->u1); ++u) visit(v * w + u);
  } else {
    for (int k = 0; k < P.cols(); ++k) visit(k);
  }
  const int m = static_cast<int>(in_box_.size());
  if (out->cols() < std::max(m, 1)) out->resize(3, std::max<Eigen::Index>(m, 2 * out->cols()));
  if (voxel <= 0.0) {
    for (int a = 0; a < m; ++a) out->col(a) = P.col(in_box_[a]);
    return m;
  }
  if (counts_.size() < static_cast<size_t>(m)) counts_.resize(m);
  const double inv = 1.0 / voxel;
  // Voxel index relative to the box corner: all three are small and non-negative (the points
  // are inside the box, and the truncation is monotonic, so ix <= floor(extent / voxel)).
  const Vec3 ext = (hi - lo) * inv;
  const double cells = (std::floor(ext.x()) + 1) * (std::floor(ext.y()) + 1) * (std::floor(ext.z()) + 1);
  int nv = 0;
  if (cells <= kDenseVoxels) {
    nv = VoxelizeDense(P, lo, inv, static_cast<int64_t>(std::floor(ext.x())) + 1,
                       static_cast<int64_t>(std::floor(ext.y())) + 1, static_cast<int64_t>(cells), out);
  } else {
    nv = VoxelizeHashed(P, lo, inv, out);
  }
  for (int o = 0; o < nv; ++o) out->col(o) /= counts_[o];
  return nv;
}

int CloudFilter::VoxelizeHashed(const Points& P, const Vec3& lo, double inv, Points* out) {
  const int m = static_cast<int>(in_box_.size());
  // Open-addressing hash on the voxel index (relative to the box corner, so all three
  // indices are small and non-negative), kept at most half full. Sized by the voxel count
  // (grown by rehashing when it fills), not by the in-box pixel count: the voxels are ~10×
  // fewer than the pixels, and a table sized for the pixels cost a 0.5 MB clear per frame and
  // a cache miss per pixel. The output (voxels in order of their first pixel, sums in pixel
  // order) does not depend on the table size.
  if (keys_.size() < 1024) {
    keys_.resize(1024);
    slot_out_.resize(1024);
  }
  size_t cap = keys_.size();
  std::fill(keys_.begin(), keys_.end(), int64_t{-1});
  // Fibonacci hashing of the packed key (so a rehash needs only the key).
  auto hash = [](int64_t key) { return static_cast<size_t>((static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> 32); };
  int nv = 0;
  for (int a = 0; a < m; ++a) {
    const auto p = P.col(in_box_[a]);
    const auto [ix, iy, iz] = VoxelOf(p, lo, inv);
    const int64_t key = ix | (iy << 21) | (iz << 42);
    size_t h = hash(key) & (cap - 1);
    while (keys_[h] != -1 && keys_[h] != key) h = (h + 1) & (cap - 1);
    if (keys_[h] == -1) {
      keys_[h] = key;
      slot_out_[h] = nv;
      out->col(nv) = p;
      counts_[nv] = 1;
      ++nv;
      if (2 * static_cast<size_t>(nv) > cap) {  // rehash into twice the size
        const std::vector<int64_t> old_keys(keys_.begin(), keys_.begin() + cap);
        const std::vector<int> old_slots(slot_out_.begin(), slot_out_.begin() + cap);
        cap *= 2;
        keys_.assign(cap, -1);
        slot_out_.resize(cap);
        for (size_t k = 0; k < old_keys.size(); ++k) {
          const int64_t kk = old_keys[k];
          if (kk == -1) continue;
          size_t g = hash(kk) & (cap - 1);
          while (keys_[g] != -1) g = (g + 1) & (cap - 1);
          keys_[g] = kk;
          slot_out_[g] = old_slots[k];
        }
      }
    } else {
      const int o = slot_out_[h];
      out->col(o) += p;
      ++counts_[o];
    }
  }
  return nv;
}

// A dense table over the box's voxels (boxes up to kDenseVoxels): one load per pixel, no
// hashing or probing. Entries are stamped with the call's epoch, so the table is never
// cleared (the tracker's box moves every frame; clearing it would cost more than the pixels).
// The same output as the hash: voxels in order of their first pixel, sums in pixel order.
int CloudFilter::VoxelizeDense(const Points& P, const Vec3& lo, double inv, int64_t nx, int64_t ny, int64_t cells,
                               Points* out) {
  const int m = static_cast<int>(in_box_.size());
  if (dense_.size() < static_cast<size_t>(cells) || ++epoch_ >= (int64_t{1} << 31)) {
    dense_.assign(std::max<size_t>(cells, dense_.size()), 0);
    epoch_ = 1;
  }
  const int64_t tag = epoch_ << 32;
  int nv = 0;
  for (int a = 0; a < m; ++a) {
    const auto p = P.col(in_box_[a]);
    const auto [ix, iy, iz] = VoxelOf(p, lo, inv);
    int64_t& e = dense_[ix + nx * (iy + ny * iz)];
    if ((e & ~int64_t{0xffffffff}) != tag) {
      e = tag | nv;
      out->col(nv) = p;
      counts_[nv] = 1;
      ++nv;
    } else {
      const int o = static_cast<int>(e & 0xffffffff);
      out->col(o) += p;
      ++counts_[o];
    }
  }
  return nv;
}

Points CropAndVoxelize(const PointCloud& cloud_W, const Aabb& box_W, double voxel) {
  CloudFilter f;
  Points out;
  const int n = f.Apply(cloud_W, box_W, voxel, &out);
  return out.leftCols(n);
}

}  // namespace sb::tracking
