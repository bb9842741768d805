#pragma once
/// Depth images as the camera produces them (before back-projection).
#include <cstdint>
#include <vector>

namespace sb::render {

/// A depth image in the camera's pixel grid.
/// Layout: row-major, TOP row first (OpenCV / librealsense order, NOT OpenGL's bottom-up):
/// pixel (u, v) is element v·width + u, u right, v down, pixel (0,0) = centre of the top-left pixel.
/// z:  eye-space depth Z along the optical axis [m] (not the ray length). 0 = no return
///     (the RealSense Z16 convention; never NaN).
/// id: MeshInstance::id of the surface seen at that pixel, 0 = background. Empty unless ids were
///     requested. After the noise model, id is kept where z > 0 and set to 0 where z was invalidated.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> z;
  std::vector<std::uint16_t> id;

  /// Sizes the buffers (no reallocation if the size is unchanged). Contents are unspecified.
  void Resize(int w, int h, bool with_ids) {
    width = w;
    height = h;
    z.resize(static_cast<std::size_t>(w) * h);
    id.resize(with_ids ? static_cast<std::size_t>(w) * h : 0);
  }
  bool HasIds() const { return !id.empty(); }
  float At(int u, int v) const { return z[static_cast<std::size_t>(v) * width + u]; }
  /// Number of pixels with z > 0.
  int CountValid() const {
    int n = 0;
    for (float d : z) n += d > 0.f;
    return n;
  }
};

}  // namespace sb::render
