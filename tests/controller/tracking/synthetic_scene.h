#pragma once
/// Synthetic inputs for the tracker, independent of the engine: a dense sample of each
/// fixture's surface, deformed by a known smooth map, placed in the world and "seen" by a
/// pinhole camera with a z-buffer (nearest surface sample per pixel), with D435-like depth
/// noise, random dropout and an optional occluding box (a gripper).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "object_fixtures.h"
#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

namespace sb::testing {

/// Dense surface samples (spacing ~1.2 mm, finer than a 424×240 pixel at 0.6 m) matching the
/// fixture's surface.
inline Points DenseSurface(const std::string& name) {
  if (name == "rope") return Rope(0.7, 0.005, 0.0012, 24, 8).p_u;
  if (name == "sheet") return Sheet(248, 176).p_u;
  return Volume(Vec3(0.20, 0.10, 0.06), 0.0015).p_u;
}

/// A smooth deformation of the object frame O: twist about x by `twist` [rad] per metre of
/// x, then bend the x axis into an arc of curvature `bend` [1/m] in the x–z plane (curling
/// towards +z); isometric on the mid-surface z = 0.
struct BendTwist {
  double bend = 0.0;   ///< [1/m]
  double twist = 0.0;  ///< [rad/m]
  Vec3 Apply(const Vec3& p) const {
    const double a = twist * p.x();
    const double y = std::cos(a) * p.y() - std::sin(a) * p.z();
    const double z = std::sin(a) * p.y() + std::cos(a) * p.z();
    if (std::abs(bend) < 1e-12) return {p.x(), y, z};
    const double r = 1.0 / bend;
    const double th = bend * p.x();
    return {std::sin(th) * (r - z), y, r - std::cos(th) * (r - z)};
  }
  Points Apply(const Points& P) const {
    Points Q(3, P.cols());
    for (int j = 0; j < P.cols(); ++j) Q.col(j) = Apply(Vec3(P.col(j)));
    return Q;
  }
};

struct SensorNoise {
  double sigma_at_06 = 0.0;  ///< depth σ at 0.6 m [m], grows with z² (D435 at 424×240: ~2.7 mm)
  double dropout = 0.0;      ///< fraction of valid pixels set to NaN
};

/// An axis-aligned box in W that occludes and also appears in the cloud (a gripper).
struct Occluder {
  Vec3 min, max;
  Points Samples(double step = 0.0015) const {
    std::vector<Vec3> P;
    const Vec3 size = max - min;
    const Eigen::Vector3i m = (size / step).array().ceil().cast<int>().max(1);
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (int u = 0; u <= m(a1); ++u)
          for (int v = 0; v <= m(a2); ++v) {
            Vec3 p;
            p(axis) = side ? max(axis) : min(axis);
            p(a1) = min(a1) + size(a1) * u / m(a1);
            p(a2) = min(a2) + size(a2) * v / m(a2);
            P.push_back(p);
          }
      }
    Points out(3, P.size());
    for (size_t j = 0; j < P.size(); ++j) out.col(j) = P[j];
    return out;
  }
};

/// Z-buffer "render": each pixel keeps the nearest sample that projects into it.
class SyntheticCamera {
 public:
  SyntheticCamera(const CameraIntrinsics& K, const Isometry3& X_WC) : K_(K), X_WC_(X_WC) {}
  const Isometry3& X_WC() const { return X_WC_; }
  const CameraIntrinsics& K() const { return K_; }
  Vec3 Centre() const { return X_WC_.translation(); }

  PointCloud Render(const std::vector<const Points*>& surfaces_W, const SensorNoise& noise = {},
                    uint32_t seed = 1) const {
    const int W = K_.width, H = K_.height;
    std::vector<double> zbuf(W * H, std::numeric_limits<double>::infinity());
    PointCloud c;
    c.width = W;
    c.height = H;
    c.p_W = Points::Constant(3, W * H, std::numeric_limits<double>::quiet_NaN());
    const Isometry3 X_CW = X_WC_.inverse();
    for (const Points* S : surfaces_W)
      for (int j = 0; j < S->cols(); ++j) {
        const Vec3 p_C = X_CW * Vec3(S->col(j));
        if (p_C.z() <= K_.near) continue;
        const Eigen::Vector2d uv = K_.Project(p_C);
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        if (u < 0 || u >= W || v < 0 || v >= H) continue;
        const int k = v * W + u;
        if (p_C.z() < zbuf[k]) {
          zbuf[k] = p_C.z();
          c.p_W.col(k) = S->col(j);
        }
      }
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> unif(0.0, 1.0);
    const Vec3 o = Centre();
    for (int k = 0; k < W * H; ++k) {
      if (!std::isfinite(zbuf[k])) continue;
      if (noise.dropout > 0 && unif(rng) < noise.dropout) {
        c.p_W.col(k).setConstant(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      if (noise.sigma_at_06 > 0) {
        // Depth noise along the ray through the point: z' = z + σ(z)·N, σ ∝ z².
        const double z = zbuf[k];
        const double dz = noise.sigma_at_06 * (z / 0.6) * (z / 0.6) * gauss(rng);
        c.p_W.col(k) = o + (c.p_W.col(k) - o) * (1.0 + dz / z);
      }
    }
    return c;
  }

 private:
  CameraIntrinsics K_;
  Isometry3 X_WC_;
};

/// The default test camera: 0.6 m from the object centre at the origin of W, looking down
/// at it obliquely (the object's +z faces the camera).
inline SyntheticCamera DefaultCamera(const Vec3& target_W = Vec3::Zero()) {
  const Vec3 eye = target_W + Vec3(0.0, -0.25, 0.545);  // |eye − target| ≈ 0.6 m
  return SyntheticCamera(CameraIntrinsics::D435_424x240(), LookAt(eye, target_W, Vec3::UnitY()));
}

inline double Rms(const Points& A, const Points& B) {
  return std::sqrt((A - B).colwise().squaredNorm().mean());
}

}  // namespace sb::testing
