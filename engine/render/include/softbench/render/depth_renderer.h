#pragma once
/// Offscreen metric depth renderer (OSMesa / llvmpipe, no display needed).
///
/// Writes exact linear eye-space Z (interpolated camera-frame z into an R32F colour attachment,
/// not a linearised depth buffer): error ~1e-6 m against analytic geometry (measured: 1.2e-6 m
/// on a tilted 3 m plane at 1.2 m). Vertices and poses go to GL as float32: a huge triangle
/// (a 20 m table quad) gives ~1e-5 m; tessellate big planes (MakePlane nx, ny) if that matters. Back faces are
/// drawn (cloth is two-sided, no culling). Uses the pinhole model of sb::CameraIntrinsics with
/// the +0.5 pixel-centre offset folded into the GL projection.
///
/// GL context: one OSMesa context per thread, created lazily by the first renderer on that
/// thread (~20 ms, plus ~25 ms of llvmpipe JIT on the first frame) and shared by all renderers
/// (depth and figure) on that thread. Construct as many renderers as you like; each must be
/// used on the thread that created it. Before the first context is created, the library calls
/// mallopt(M_MMAP_THRESHOLD, 64 MiB) and mallopt(M_TRIM_THRESHOLD, 128 MiB): llvmpipe frees and
/// reallocates big buffers each frame and glibc's dynamic mmap threshold makes draws 2.5× slower.
/// Pin GALLIUM_DRIVER=llvmpipe (softpipe rasterises differently) and LP_NUM_THREADS=0 on 2 cores.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"
#include "softbench/render/depth_image.h"

namespace sb::render {

/// One mesh placed in the scene. The mesh is not copied and must outlive the call.
struct MeshInstance {
  const TriangleMesh* mesh = nullptr;       ///< vertices in the mesh frame M [m]; faces index V
  Isometry3 X_WM = Isometry3::Identity();  ///< pose of M in world W
  std::uint16_t id = 1;                     ///< written to DepthImage::id; 0 is reserved (background)
};

enum class RenderStatus {
  kOk,              ///< at least one pixel has a return
  kNoValidPixels,   ///< nothing in view (empty scene, camera looking away, all beyond near/far)
};
const char* ToString(RenderStatus s);

struct RenderResult {
  RenderStatus status = RenderStatus::kOk;
  int num_valid = 0;        ///< pixels with z > 0
  int num_triangles = 0;    ///< triangles submitted
  double draw_ms = 0;       ///< upload + draw + glFinish [ms]
  double readback_ms = 0;   ///< glReadPixels + row flip [ms]
  std::string BriefReport() const;  ///< e.g. "ok: 11250 px valid, 4302 tris, draw 0.61 ms, read 0.04 ms"
};

class DepthRenderer {
 public:
  /// Throws std::runtime_error if no OSMesa context can be created.
  DepthRenderer();
  ~DepthRenderer();
  DepthRenderer(const DepthRenderer&) = delete;
  DepthRenderer& operator=(const DepthRenderer&) = delete;

  /// Renders `scene` seen by a camera with intrinsics K at pose X_WC (OpenCV frame: x right,
  /// y down, z forward) into `out` (resized to K.width × K.height).
  /// Pixels with no surface in [K.near, K.far] get z = 0.
  /// Throws std::invalid_argument (naming the field) on invalid K, a null mesh, a face index
  /// out of range, or non-finite vertices/poses. An empty scene or empty meshes are valid input
  /// and give status kNoValidPixels.
  RenderResult Render(const CameraIntrinsics& K, const Isometry3& X_WC, std::span<const MeshInstance> scene,
                      DepthImage* out, bool want_ids = false);

  /// GL_RENDERER and GL_VERSION strings of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 ...".
  std::string GlInfo() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb::render
