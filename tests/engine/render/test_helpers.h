#pragma once
// Shared fixtures for the render tests: one renderer per test binary (the GL context is per
// thread anyway; this also avoids re-JITting shaders in every test case).
#include "softbench/render/depth_renderer.h"

namespace sb::render::test {

inline DepthRenderer& SharedRenderer() {
  static DepthRenderer r;
  return r;
}

/// A D435-like 424×240 camera with a deliberately off-centre principal point: catches the missing
/// +0.5 pixel-centre offset and sign errors that a centred one hides.
inline CameraIntrinsics OffCentreK() {
  CameraIntrinsics K = CameraIntrinsics::D435_424x240();
  K.cx = 190.3;
  K.cy = 131.7;
  return K;
}

}  // namespace sb::render::test
