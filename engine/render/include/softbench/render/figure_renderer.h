#pragma once
/// Colour renders of the scene for figures (PNG via export.h): flat Lambert shading with a
/// headlight, alpha blending, optional wireframe, lattice nodes (square points) and edges (lines).
/// Paper convention: current shape green, desired shape red.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

namespace sb::render {

using Rgba = Eigen::Vector4f;  ///< linear colour and opacity, each in [0, 1]
inline const Rgba kCurrentGreen{0.15f, 0.70f, 0.25f, 1.0f};
inline const Rgba kDesiredRed{0.85f, 0.15f, 0.15f, 0.45f};  ///< semi-transparent by default
inline const Rgba kGripperGrey{0.55f, 0.55f, 0.6f, 1.0f};
inline const Rgba kTableBeige{0.85f, 0.80f, 0.70f, 1.0f};

struct FigureMesh {
  const TriangleMesh* mesh = nullptr;       ///< not owned
  Isometry3 X_WM = Isometry3::Identity();  ///< pose of the mesh frame in world
  Rgba rgba = kCurrentGreen;               ///< alpha < 1 → blended (drawn after opaque meshes)
  bool wireframe = false;                  ///< draw triangle edges only
};

/// A lattice (or any graph): nodes as squares, edges as 1-px lines.
struct FigureGraph {
  Points nodes_W;                 ///< 3×n [m]
  Eigen::Matrix2Xi edges;         ///< node indices
  Rgba node_rgba{0.1f, 0.2f, 0.8f, 1.0f};
  Rgba edge_rgba{0.1f, 0.2f, 0.8f, 1.0f};
  float node_size_px = 5.f;       ///< in output pixels
};

struct FigureOptions {
  Rgba background{1.f, 1.f, 1.f, 1.f};
  int supersample = 2;  ///< render at s× resolution and box-filter down (anti-aliasing), 1..4
  void Validate(const std::string& prefix = "figure") const;
};

/// 8-bit RGB, row-major, top row first.
struct ColourImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 bytes per pixel
};

/// Uses the same per-thread GL context as DepthRenderer (see depth_renderer.h).
class FigureRenderer {
 public:
  FigureRenderer();
  ~FigureRenderer();
  FigureRenderer(const FigureRenderer&) = delete;
  FigureRenderer& operator=(const FigureRenderer&) = delete;

  /// Renders from any viewpoint: K (any size, near/far used for clipping) at pose X_WC.
  /// Throws std::invalid_argument on invalid K/options/meshes.
  void Render(const CameraIntrinsics& K, const Isometry3& X_WC, std::span<const FigureMesh> meshes,
              std::span<const FigureGraph> graphs, const FigureOptions& opt, ColourImage* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Intrinsics for a figure camera: width × height, horizontal field of view [deg], centred
/// principal point, near/far clip [m].
CameraIntrinsics FigureIntrinsics(int width, int height, double hfov_deg = 60.0, double near = 0.05,
                                  double far = 20.0);

}  // namespace sb::render
