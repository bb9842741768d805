// Shape figures (see figures.h): true surfaces only — the tracked lattice is drawn on top so a
// reader sees both what the controller believed and what the object really did.
#include "softbench/bench/figures.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <fmt/format.h>

#include "softbench/render/export.h"
#include "softbench/render/figure_renderer.h"
#include "softbench/render/primitives.h"

namespace sb::bench {

Eigen::Matrix2Xi GraphEdges(const std::vector<int>& offsets, const std::vector<int>& indices) {
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i + 1 < static_cast<int>(offsets.size()); ++i)
    for (int k = offsets[i]; k < offsets[i + 1]; ++k)
      if (indices[k] > i) e.emplace_back(i, indices[k]);
  Eigen::Matrix2Xi E(2, static_cast<int>(e.size()));
  for (int c = 0; c < E.cols(); ++c) E.col(c) << e[c].first, e[c].second;
  return E;
}

namespace {

constexpr double kHfovDeg = 45.0;

// A camera looking along the scenario camera's direction, placed so the bounding sphere of
// every snapshot surface fills ~80 % of the smaller image half-angle.
Isometry3 FitCamera(const ShapeFigureInputs& in, double hfov_deg, double aspect) {
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (const auto* s : {&in.desired, &in.initial, &in.final})
    if (*s && (*s)->surface_W.NumVertices() > 0) {
      const Aabb b = BoundingBox((*s)->surface_W.V);
      lo = lo.cwiseMin(b.min), hi = hi.cwiseMax(b.max);
    }
  const Vec3 centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 0.02);
  Vec3 dir = in.target_W - in.eye_W;
  if (dir.norm() < 1e-9) dir = -Vec3::UnitZ();
  dir.normalize();
  Vec3 up = in.up_W;
  if (in.elevation_deg > 0) {
    // Same azimuth as the scenario camera (or, looking straight down, as its image "up"), lowered
    // to the given elevation with world z up, so bending out of the plane is visible.
    Vec3 h(dir.x(), dir.y(), 0);
    if (h.norm() < 0.2) h = Vec3(in.up_W.x(), in.up_W.y(), 0);
    if (h.norm() < 1e-9) h = Vec3::UnitY();
    h.normalize();
    const double el = in.elevation_deg * M_PI / 180;
    dir = std::cos(el) * h - std::sin(el) * Vec3::UnitZ();
    up = Vec3::UnitZ();
  }
  const double half = 0.5 * hfov_deg * M_PI / 180;
  const double half_min = std::atan(std::tan(half) / std::max(aspect, 1.0));  // vertical half-angle
  const double dist = radius / std::sin(half_min) * 1.05;
  return LookAt(centre - dir * dist, centre, up);
}

}  // namespace

std::string WriteShapeFigures(const std::string& dir, const ShapeFigureInputs& in, std::vector<std::string>* written) {
  try {
    if (!in.desired) return "no desired-shape snapshot (the episode ended before s* was recorded)";
    const CameraIntrinsics K = render::FigureIntrinsics(in.width, in.height, kHfovDeg, 0.01, 50.0);
    const Isometry3 X_WC = FitCamera(in, kHfovDeg, double(in.width) / in.height);
    const TriangleMesh box = render::MakeBox(Vec3(0.02, 0.02, 0.02));
    const TriangleMesh table = render::MakePlane(4.0, 4.0);
    Isometry3 X_WT = Isometry3::Identity();
    X_WT.translation() = Vec3(X_WC.translation().x(), X_WC.translation().y(), in.table_height - 0.001);
    render::FigureRenderer fr;
    render::FigureOptions fo;

    // current == nullptr: the desired shape alone, opaque.
    auto render_one = [&](const std::string& name, const ShapeSnapshot* current) {
      std::vector<render::FigureMesh> meshes;
      if (in.table) meshes.push_back({&table, X_WT, render::kTableBeige, false});
      const ShapeSnapshot& shown = current ? *current : *in.desired;
      for (const auto& X : shown.X_WG) meshes.push_back({&box, X, render::kGripperGrey, false});
      if (current) meshes.push_back({&current->surface_W, Isometry3::Identity(), render::kCurrentGreen, false});
      render::Rgba red = render::kDesiredRed;
      if (!current) red.w() = 1.0f;
      meshes.push_back({&in.desired->surface_W, Isometry3::Identity(), red, false});
      std::vector<render::FigureGraph> graphs;
      if (in.draw_lattice && shown.lattice_W.cols() > 0) {
        render::FigureGraph g;
        g.nodes_W = shown.lattice_W;
        g.edges = in.lattice_edges;
        g.node_size_px = 4.f;
        graphs.push_back(std::move(g));
      }
      render::ColourImage img;
      fr.Render(K, X_WC, meshes, graphs, fo, &img);
      const std::string path = dir + "/" + name;
      render::SavePng(path, img);
      if (written) written->push_back(name);
    };
    render_one("desired.png", nullptr);
    if (in.initial) render_one("initial.png", &*in.initial);
    if (in.final) render_one("final.png", &*in.final);
    return "";
  } catch (const std::exception& e) {
    return fmt::format("figures not written: {}", e.what());
  } catch (...) {
    return "figures not written: unknown error";
  }
}

}  // namespace sb::bench
