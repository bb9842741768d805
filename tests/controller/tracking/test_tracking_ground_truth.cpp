// Ground truth: a Bullet object (engine/sim) held by two grippers, bent and twisted by them,
// rendered by the OSMesa depth camera (engine/render) with and without D435 noise, tracked;
// error = tracked p^c against the simulator's true positions of the same surface samples.
// The scene: ground_truth_scene.h; the representation floor of the same frames:
// test_tracking_floor.cpp.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>

#include "ground_truth_scene.h"

using namespace sb;

namespace {

struct GtFigures {
  double final_clean = 0, final_noisy = 0, max_clean = 0, max_noisy = 0, sag = 0;
  double untracked = 0;  ///< RMS of the rest shape p^u against the final truth (no tracking)
  int lost = 0, converged = 0, tracked = 0;
  bool finite = true;
  std::string trace;  ///< clean RMS per frame [mm]
};

GtFigures RunGroundTruth(const std::string& name, const testing::GtCase& c, int frames) {
  testing::GtScene scene(c);
  const Points& p_u = scene.RestPoints();
  lattice::LatticeOptions lo;
  lo.nodes = c.nodes;
  const lattice::LatticeModel model = lattice::LatticeModel::Build(p_u, lo);
  tracking::TrackerOptions to;
  to.gripper_exclusion_radius = 0.03;
  to.fit = tracking::LatticeFitOptions::CameraTuned();  // Γ = 1, λ = 0.5; the paper's weights: see below
  tracking::Tracker clean(model, to), noisy(model, to);
  for (const tracking::GripperPose& g : scene.Grippers()) {
    const auto nodes = clean.NearestNodes(g.X_WG.translation(), 8);
    clean.SetKnownNodes(g.id, nodes, g.X_WG);
    noisy.SetKnownNodes(g.id, nodes, g.X_WG);
  }

  GtFigures fig;
  for (int k = 0; k < frames; ++k) {
    scene.Advance(k);  // k = 0: sags under gravity between the grippers
    const std::vector<tracking::GripperPose> gp = scene.Grippers();
    const Points truth = scene.Truth();
    if (k == 0) fig.sag = (truth - p_u).colwise().norm().maxCoeff();
    fig.untracked = std::sqrt((truth - p_u).colwise().squaredNorm().mean());
    scene.Capture(k);
    for (int n = 0; n < 2; ++n) {
      tracking::Tracker& tr = n == 0 ? clean : noisy;
      const tracking::TrackResult r = tr.Track(scene.Cloud(n == 1), scene.X_WC().translation(), gp, &scene.View());
      fig.lost += r.status == tracking::TrackStatus::kTrackingLost || r.status == tracking::TrackStatus::kSolveFailed;
      fig.converged += r.status == tracking::TrackStatus::kOk;
      ++fig.tracked;
      fig.finite = fig.finite && tr.LatticeShape().allFinite();
      const double rms = std::sqrt((tr.ObjectShape() - truth).colwise().squaredNorm().mean());
      if (n == 0) fig.trace += " " + std::to_string(static_cast<int>(std::lround(1e4 * rms)) / 10.0).substr(0, 4);
      if (n == 0) fig.final_clean = rms, fig.max_clean = std::max(fig.max_clean, rms);
      else fig.final_noisy = rms, fig.max_noisy = std::max(fig.max_noisy, rms);
      if (k == frames - 1) std::printf("[figures] gt %-6s %s: %s\n", name.c_str(), n ? "noisy" : "clean", r.Report().c_str());
    }
  }
  std::printf("[figures] gt %-6s sag %.1f mm; final RMS clean %.2f mm, noisy %.2f mm; max over frames %.2f / %.2f mm; untracked %.1f mm; lost %d; status ok %d/%d\n",
              name.c_str(), 1e3 * fig.sag, 1e3 * fig.final_clean, 1e3 * fig.final_noisy, 1e3 * fig.max_clean,
              1e3 * fig.max_noisy, 1e3 * fig.untracked, fig.lost, fig.converged, fig.tracked);
  std::printf("[figures] gt %-6s clean RMS per frame [mm]:%s\n", name.c_str(), fig.trace.c_str());
  return fig;
}

}  // namespace

TEST_CASE("Ground truth: Bullet objects bent and twisted by grippers, rendered, tracked", "[tracking][ground_truth][slow]") {
  for (const auto& [name, c] : testing::GroundTruthCases()) {
    DYNAMIC_SECTION(name) {
      const GtFigures f = RunGroundTruth(name, c, 16);
      CHECK(f.finite);
      CHECK(f.lost == 0);
      // The accuracy targets, on every object and every frame: <= 2 mm RMS noise-free, <= 5 mm
      // with the D435 noise model. Measured (max over the frames, clean / noisy): rope 1.26 /
      // 2.07 mm, paper 1.24 / 1.18, foam 1.93 / 1.86 (with the paper's weights Γ = 0.1, λ = 1,
      // the defaults: final 2.80 / 2.70, 1.69 / 1.67, 3.30 / 2.98). The representation floor of the same frames is 0.13 / 0.16 /
      // 0.31 mm (test_tracking_floor.cpp).
      CHECK(f.max_clean <= 0.002);
      CHECK(f.max_noisy <= 0.005);
      // Negative control: the objects really deform (not tracking at all would be far off).
      CHECK(f.untracked > 3 * f.max_clean);  // measured 44 / 38 / 11 mm untracked
    }
  }
}
