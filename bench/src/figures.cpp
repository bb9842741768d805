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

#include <stb/stb_easy_font.h>

namespace sb::bench {

namespace {

constexpr double kHfovDeg = 45.0;
constexpr int kTitleBand = 56;   // px kept free at the top (title, caption)
constexpr int kLegendBand = 40;  // px kept free at the bottom (legend)

// Viewing direction and up vector of the figure camera (see ShapeFigureInputs).
void ViewAxes(const ShapeFigureInputs& in, Vec3* dir_out, Vec3* up_out) {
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
  if (dir.cross(up).norm() < 1e-6) up = std::abs(dir.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitY();
  *dir_out = dir, *up_out = up;
}

// A camera looking along the figure direction, centred on the surfaces' projected extent and
// as close as possible while every surface vertex of every snapshot stays inside the image
// region between the title and legend bands (a bounding sphere left elongated objects tiny).
Isometry3 FitCamera(const ShapeFigureInputs& in, const CameraIntrinsics& K) {
  Vec3 dir, up;
  ViewAxes(in, &dir, &up);
  const Vec3 right = dir.cross(up).normalized(), u = right.cross(dir);
  std::vector<Vec3> pts;
  for (const auto* s : {&in.desired, &in.initial, &in.final})
    if (*s)
      for (Eigen::Index i = 0; i < (*s)->surface_W.V.cols(); ++i) pts.push_back((*s)->surface_W.V.col(i));
  if (pts.empty()) return LookAt(in.eye_W, in.target_W, in.up_W);
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (const auto& p : pts) {
    const Vec3 q(right.dot(p), u.dot(p), dir.dot(p));
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  // Centre of the projected extent; the usable region is offset by the bands.
  const Vec3 centre = right * 0.5 * (lo.x() + hi.x()) + u * 0.5 * (lo.y() + hi.y()) + dir * 0.5 * (lo.z() + hi.z());
  const double usable_h = std::max(0.2 * K.height, double(K.height - kTitleBand - kLegendBand));
  const double tx = 0.5 * K.width * 0.92 / K.fx, ty = 0.5 * usable_h * 0.94 / K.fy;
  // Shift the image centre down by half the band difference (title band is taller).
  const double shift_px = 0.5 * (kTitleBand - kLegendBand);
  double d = 0.05, zmin = 0;
  for (const auto& p : pts) {
    const Vec3 r = p - centre;
    const double px = std::abs(right.dot(r)), py = std::abs(u.dot(r)), pz = dir.dot(r);
    d = std::max({d, px / tx - pz, py / ty - pz});
    zmin = std::min(zmin, pz);
  }
  d = std::max(d, -zmin + 0.02);
  // Move the camera up so the object centre lands shift_px below the image centre.
  const Vec3 eye = centre - dir * d + u * (shift_px / K.fy * d);
  return LookAt(eye, eye + dir, up);
}

struct LegendItem {
  render::Rgba rgba;
  std::string label;
};

std::uint8_t Byte(float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f); }

void FillRect(render::ColourImage* img, int x0, int y0, int w, int h, const std::uint8_t c[3]) {
  for (int y = std::max(0, y0); y < std::min(img->height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(img->width, x0 + w); ++x)
      for (int k = 0; k < 3; ++k) img->rgb[3 * (static_cast<size_t>(y) * img->width + x) + k] = c[k];
}

// Over white (as the semi-transparent desired shape appears on the background).
void SwatchColour(const render::Rgba& c, std::uint8_t out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = Byte(c[k] * c[3] + (1.f - c[3]));
}

void DrawLegend(render::ColourImage* img, const std::vector<LegendItem>& items) {
  const std::uint8_t black[3] = {20, 20, 20};
  int x = 12;
  const int y = img->height - kLegendBand + 12;
  for (const auto& it : items) {
    std::uint8_t c[3];
    SwatchColour(it.rgba, c);
    FillRect(img, x - 1, y - 1, 18, 18, black);
    FillRect(img, x, y, 16, 16, c);
    x += 22;
    x += DrawText(&img->rgb, img->width, img->height, x, y + 1, it.label, black, 2) + 18;
  }
}

// Blends the lattice-only render over the surfaces wherever it drew (non-background pixels).
void CompositeLattice(render::ColourImage* base, const render::ColourImage& lattice, float alpha) {
  for (size_t i = 0; i + 2 < lattice.rgb.size(); i += 3) {
    if (lattice.rgb[i] == 255 && lattice.rgb[i + 1] == 255 && lattice.rgb[i + 2] == 255) continue;
    // Anti-aliased edge pixels are partly background: weight by their darkness.
    const float cover = 1.f - std::min({lattice.rgb[i], lattice.rgb[i + 1], lattice.rgb[i + 2]}) / 255.f;
    const float a = alpha * std::clamp(cover * 1.6f, 0.f, 1.f);
    for (int k = 0; k < 3; ++k)
      base->rgb[i + k] = static_cast<std::uint8_t>(base->rgb[i + k] * (1.f - a) + lattice.rgb[i + k] * a + 0.5f);
  }
}

}  // namespace

std::string FinalCaption(const nlohmann::json& summary) {
  const std::string status =
      summary.contains("status") && summary["status"].is_string() ? summary["status"].get<std::string>() : "?";
  std::string rmse = "n/a";
  if (summary.contains("shape_rmse_m") && summary["shape_rmse_m"].is_object()) {
    const auto& f = summary["shape_rmse_m"].value("final", nlohmann::json());
    if (f.is_number()) rmse = fmt::format("{:.1f} mm", f.get<double>() * 1e3);
  }
  return fmt::format("status {}, final true RMSE {}", status, rmse);
}

int DrawText(std::vector<std::uint8_t>* rgb, int width, int height, int x, int y, const std::string& text,
             const std::uint8_t colour[3], int scale) {
  if (text.empty() || scale < 1) return 0;
  std::string t = text;
  for (char& c : t)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  std::vector<char> buf(t.size() * 270 + 64);  // ~270 bytes of quads per glyph at most
  unsigned char col[4] = {colour[0], colour[1], colour[2], 255};
  const int quads = stb_easy_font_print(0, 0, t.data(), col, buf.data(), static_cast<int>(buf.size()));
  const float* v = reinterpret_cast<const float*>(buf.data());
  for (int q = 0; q < quads; ++q) {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (int k = 0; k < 4; ++k) {
      const float* p = v + (q * 4 + k) * 4;  // x, y, z, colour (4 bytes) per vertex
      x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]), y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
    }
    const int X0 = x + static_cast<int>(std::lround(x0 * scale)), X1 = x + static_cast<int>(std::lround(x1 * scale));
    const int Y0 = y + static_cast<int>(std::lround(y0 * scale)), Y1 = y + static_cast<int>(std::lround(y1 * scale));
    for (int yy = std::max(0, Y0); yy < std::min(height, Y1); ++yy)
      for (int xx = std::max(0, X0); xx < std::min(width, X1); ++xx)
        for (int k = 0; k < 3; ++k) (*rgb)[3 * (static_cast<size_t>(yy) * width + xx) + k] = colour[k];
  }
  return stb_easy_font_width(t.data()) * scale;
}

std::string WriteShapeFigures(const std::string& dir, const ShapeFigureInputs& in, std::vector<std::string>* written) {
  try {
    if (!in.desired) return "no desired-shape snapshot (the episode ended before s* was recorded)";
    const CameraIntrinsics K = render::FigureIntrinsics(in.width, in.height, kHfovDeg, 0.01, 50.0);
    const Isometry3 X_WC = FitCamera(in, K);
    const TriangleMesh box = render::MakeBox(Vec3(0.02, 0.02, 0.02));
    const TriangleMesh table = render::MakePlane(4.0, 4.0);
    Isometry3 X_WT = Isometry3::Identity();
    X_WT.translation() = Vec3(X_WC.translation().x(), X_WC.translation().y(), in.table_height - 0.001);
    render::FigureRenderer fr;
    render::FigureOptions fo;
    const render::Rgba lattice_blue{0.05f, 0.15f, 0.75f, 1.0f};
    const std::uint8_t black[3] = {20, 20, 20};

    // current == nullptr: the desired shape alone, opaque.
    auto render_one = [&](const std::string& name, const ShapeSnapshot* current, const std::string& instant,
                          const std::string& caption) {
      std::vector<render::FigureMesh> meshes;
      if (in.table) meshes.push_back({&table, X_WT, render::kTableBeige, false});
      const ShapeSnapshot& shown = current ? *current : *in.desired;
      for (const auto& X : shown.X_WG) meshes.push_back({&box, X, render::kGripperGrey, false});
      if (current) meshes.push_back({&current->surface_W, Isometry3::Identity(), render::kCurrentGreen, false});
      render::Rgba red = render::kDesiredRed;
      if (!current) red.w() = 1.0f;
      meshes.push_back({&in.desired->surface_W, Isometry3::Identity(), red, false});
      render::ColourImage img;
      fr.Render(K, X_WC, meshes, {}, fo, &img);
      const bool lattice = in.draw_lattice && shown.lattice_W.cols() > 0;
      if (lattice) {
        render::FigureGraph g;
        g.nodes_W = shown.lattice_W;
        g.edges = in.lattice_edges;
        g.node_size_px = 3.f;
        g.node_rgba = g.edge_rgba = lattice_blue;
        render::ColourImage lat;
        fr.Render(K, X_WC, {}, std::vector<render::FigureGraph>{g}, fo, &lat);
        CompositeLattice(&img, lat, 0.5f);
      }
      const std::string title = in.title.empty() ? instant : in.title + " - " + instant;
      DrawText(&img.rgb, img.width, img.height, 12, 8, title, black, 2);
      if (!caption.empty()) {
        const bool good = caption.rfind("status converged", 0) == 0;
        const std::uint8_t c[3] = {static_cast<std::uint8_t>(good ? 20 : 190), static_cast<std::uint8_t>(good ? 120 : 20),
                                   20};
        DrawText(&img.rgb, img.width, img.height, 12, 32, caption, c, 2);
      }
      std::vector<LegendItem> legend;
      if (current) legend.push_back({render::kCurrentGreen, "current (true)"});
      legend.push_back({red, current ? "desired (true)" : "desired shape (true)"});
      if (lattice) legend.push_back({lattice_blue, current ? "tracked lattice" : "tracked lattice s*"});
      if (!shown.X_WG.empty()) legend.push_back({render::kGripperGrey, "grippers"});
      DrawLegend(&img, legend);
      const std::string path = dir + "/" + name;
      render::SavePng(path, img);
      if (written) written->push_back(name);
    };
    render_one("desired.png", nullptr, "desired shape (end of the desired phase)", "");
    if (in.initial) render_one("initial.png", &*in.initial, "start of servoing", "");
    if (in.final) render_one("final.png", &*in.final, "end of the episode", in.final_caption);
    return "";
  } catch (const std::exception& e) {
    return fmt::format("figures not written: {}", e.what());
  } catch (...) {
    return "figures not written: unknown error";
  }
}

}  // namespace sb::bench
