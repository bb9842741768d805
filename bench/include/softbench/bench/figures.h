#pragma once
/// Shape figures of an episode (paper figs. 8–13 convention): the TRUE simulator surface at the
/// desired configuration (red), at the start of servoing and at the end (green), rendered with
/// render::FigureRenderer and written as PNGs:
///   desired.png  the desired shape alone (red, opaque), with the recorded lattice s*;
///   initial.png  initial shape (green) + desired (red, semi-transparent), tracked lattice;
///   final.png    final shape (green) + desired (red, semi-transparent), tracked lattice.
/// Every figure carries a title line (episode and instant) and a colour legend; final.png also
/// the caption (status and final true RMSE). The lattice is composited at partial opacity over
/// the shaded surfaces, so it never hides them. The figure camera is placed so the surfaces'
/// projection fills most of the image between the title and the legend.
/// Only the figures whose snapshots exist are written (an episode that ends before servoing
/// has no initial/final snapshot).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softbench/common/geometry.h"

namespace sb::bench {

/// One captured instant: the true surface mesh (world frame [m]), the gripper poses and the
/// tracked lattice nodes (3×nl, may be empty).
struct ShapeSnapshot {
  TriangleMesh surface_W;
  std::vector<Isometry3> X_WG;
  Points lattice_W;
};

struct ShapeFigureInputs {
  std::optional<ShapeSnapshot> desired, initial, final;
  Eigen::Matrix2Xi lattice_edges;  ///< node-index pairs of the lattice graph (may be empty)
  bool draw_lattice = true;
  /// Viewing direction and up vector of the figure camera (world) — the scenario camera's.
  /// The figure camera looks along (target − eye) but is placed so that every snapshot's
  /// surface fits the image (a fixed camera often crops or shows the shape tiny).
  Vec3 eye_W = Vec3(0, -0.5, 1.0), target_W = Vec3::Zero(), up_W = Vec3::UnitY();
  /// > 0: look from this elevation above the horizontal [deg] (world z up) at the scenario
  /// camera's azimuth instead of along its axis — a top-down camera hides out-of-plane bending.
  double elevation_deg = 0;
  bool table = false;          ///< draw the table plane
  double table_height = 0.0;   ///< [m]
  int width = 800, height = 600;
  std::string title;           ///< e.g. "T2.1 seed 1" (each figure appends its instant)
  std::string final_caption;   ///< written on final.png, e.g. "status converged, true RMSE 3.1 mm"
};

/// "status <s>, true RMSE <x> mm" from an episode summary (summary.json keys status,
/// shape_rmse_m.final); "n/a" for a missing RMSE.
std::string FinalCaption(const nlohmann::json& summary);

/// Draws ASCII text into an RGB image (stb_easy_font glyphs, `scale` × their 6×12 px cell),
/// top-left corner at (x, y) in pixels; clipped to the image. Returns the text's width [px].
int DrawText(std::vector<std::uint8_t>* rgb, int width, int height, int x, int y, const std::string& text,
             const std::uint8_t colour[3], int scale = 2);

/// Writes the figures into dir. Never throws: returns "" on success or a one-line warning
/// (what failed) — figures must never make an episode fail.
std::string WriteShapeFigures(const std::string& dir, const ShapeFigureInputs& in,
                              std::vector<std::string>* written = nullptr);

}  // namespace sb::bench
