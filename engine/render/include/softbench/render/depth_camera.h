#pragma once
/// The whole simulated camera: render → D435 noise → back-projection, with preallocated
/// buffers and per-stage timings. This is what the bench wires; tests use the parts.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/render/back_projection.h"
#include "softbench/render/d435_noise.h"
#include "softbench/render/depth_renderer.h"

namespace sb::render {

struct DepthCameraConfig {
  CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  NoiseOptions noise;            ///< NoiseOptions::Off() for an ideal camera
  std::uint64_t seed = 0;        ///< noise seed; frame index comes with each Capture
  bool want_ids = true;          ///< render the mesh-id attachment (needed for keep_ids)
  std::vector<std::uint16_t> keep_ids;  ///< if not empty, the unorganised cloud keeps only these ids
  bool organised_cloud = true;   ///< also fill organised_cloud() (0.1 ms at 424×240, 0.5 ms at 848×480)
  void Validate(const std::string& prefix = "camera") const;
};

struct CaptureTimings {
  double draw_ms = 0, readback_ms = 0, noise_ms = 0, backproject_ms = 0;
  double Total() const { return draw_ms + readback_ms + noise_ms + backproject_ms; }
};

struct CaptureResult {
  RenderStatus status = RenderStatus::kOk;  ///< kNoValidPixels also if the noise removed every point
  int num_points = 0;                       ///< points in cloud()
  CaptureTimings timings;
  std::string BriefReport() const;          ///< "ok: 10412 pts, 2.1 ms (draw 0.6, read 0.04, noise 1.2, bp 0.2)"
};

/// Default overhead pose for the workspace around the world origin (z up): eye at
/// (0, −0.25, 0.75) m looking at (0, 0, 0.05), image up = world +y. The paper gives no pose
/// ("an overhead camera facing the manipulation area"); this keeps a 0.3 m object at
/// ~0.74 m, where a 424×240 D435 has σ_Z ≈ 4.1 mm.
Isometry3 DefaultCameraPose();

class DepthCamera {
 public:
  explicit DepthCamera(DepthCameraConfig config = {});  ///< validates (throws std::invalid_argument)
  const DepthCameraConfig& config() const { return cfg_; }

  /// One frame. Deterministic in (config.seed, frame_index). Throws as DepthRenderer::Render.
  CaptureResult Capture(const Isometry3& X_WC, std::span<const MeshInstance> scene, std::uint64_t frame_index);

  const DepthImage& clean_depth() const { return clean_; }  ///< exact render
  const DepthImage& depth() const { return noisy_; }        ///< after noise (= clean if noise off)
  const PointCloud& organised_cloud() const { return organised_; }  ///< world frame, NaN invalid; empty if
                                                                    ///< config.organised_cloud is false
  const PointCloud& cloud() const { return cloud_; }  ///< world frame, finite, filtered by keep_ids

 private:
  DepthCameraConfig cfg_;
  DepthRenderer renderer_;
  D435Noise noise_;
  BackProjector bp_;
  DepthImage clean_, noisy_;
  PointCloud organised_, cloud_;
};

}  // namespace sb::render
