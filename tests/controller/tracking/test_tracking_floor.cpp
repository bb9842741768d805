// The representation floor of the lattice tracker on the engine ground truth
// (ground_truth_scene.h, the frames of test_tracking_ground_truth.cpp): how well can ANY
// lattice shape s reproduce the true object points p = B s, given perfect data?
//   ls_all   min_s Σ_j ‖(B s)_j − p_j‖² over all 1000 samples, no prior: the pure
//            piecewise-linear floor of the lattice (nothing the tracker does can go lower)
//   arap_all the tracker's fit (LatticeFitter, its Γ / λ weights) to all true points
//   arap_vis the same, fitted to the samples the camera sees only (the hidden side follows
//            the ARAP prior, as in tracking), error over all samples
//   vis_kn   arap_vis with the gripper-held nodes fixed at their grasp-time offsets, the
//            information the tracker has: a tracker with exact correspondences gets this
// and the tracker itself (default options) on the noise-free and noisy clouds. Each at the
// default lattice and finer ones. Errors: RMS over the 1000 samples [m].
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "ground_truth_scene.h"
#include "lattice_floor.h"

using namespace sb;

namespace {

using testing::LeastSquaresFit;

double Rms(const Points& a, const Points& b) { return std::sqrt((a - b).colwise().squaredNorm().mean()); }

struct Floors {
  double ls_all = 0, arap_all = 0, arap_vis = 0, vis_known = 0, clean = 0, noisy = 0;
  double clean_seen = 0;  // the noise-free tracker's error over the visible samples only
  double seen_normal = 0;  // ... its component along the tracked surface normal
  int arap_it_max = 0;      // flip-flop iterations of the floor fits (converged to 1e-7 m)
  int ok_frames = 0, frames = 0;  // tracker status kOk over both trackers
};

// One lattice: the model, the floor fitters (warm-started frame to frame) and two trackers.
struct LatticeRun {
  std::array<int, 3> nodes;
  lattice::LatticeModel model;
  std::unique_ptr<tracking::LatticeFitter> fit_all, fit_vis, fit_known;
  Points s_all, s_vis, s_known;
  lattice::Rotations R_all, R_vis, R_known;
  std::vector<int> known;
  Points known_G;  // known nodes in their gripper's frame at grasp time (the tracker's offsets)
  std::unique_ptr<tracking::Tracker> clean, noisy;
  Floors last, max;

  LatticeRun(const std::array<int, 3>& n, const Points& p_u, const std::vector<tracking::GripperPose>& grips)
      : nodes(n), model(Build(n, p_u)) {
    tracking::TrackerOptions to;
    to.gripper_exclusion_radius = 0.03;  // as test_tracking_ground_truth.cpp
    to.fit = tracking::LatticeFitOptions::CameraTuned();
    tracking::LatticeFitOptions fo = to.fit;  // the tracker's Γ and λ, iterated to convergence
    fo.max_iterations = 2000;
    fo.tolerance = 1e-7;
    fo.anderson_depth = 5;
    fit_all = std::make_unique<tracking::LatticeFitter>(model, fo);
    fit_vis = std::make_unique<tracking::LatticeFitter>(model, fo);
    fit_known = std::make_unique<tracking::LatticeFitter>(model, fo);
    s_all = s_vis = s_known = model.RestNodes();
    clean = std::make_unique<tracking::Tracker>(model, to);
    noisy = std::make_unique<tracking::Tracker>(model, to);
    for (const tracking::GripperPose& g : grips) {
      const std::vector<int> nn = clean->NearestNodes(g.X_WG.translation(), 8);
      clean->SetKnownNodes(g.id, nn, g.X_WG);
      noisy->SetKnownNodes(g.id, nn, g.X_WG);
      for (int i : nn) known.push_back(i);
    }
    known_G.resize(3, known.size());
    for (size_t k = 0; k < known.size(); ++k) {
      const tracking::GripperPose& g = grips[k / 8];
      known_G.col(k) = g.X_WG.inverse() * Vec3(model.RestNodes().col(known[k]));
    }
    fit_known->SetKnownNodes(known);
  }
  static lattice::LatticeModel Build(const std::array<int, 3>& n, const Points& p_u) {
    lattice::LatticeOptions lo;
    lo.nodes = n;
    return lattice::LatticeModel::Build(p_u, lo);
  }

  void Frame(testing::GtScene& scene, const Points& truth, const std::vector<int>& vis) {
    const std::vector<tracking::GripperPose> gp = scene.Grippers();
    Floors f;
    std::vector<int> all(truth.cols());
    for (int j = 0; j < truth.cols(); ++j) all[j] = j;
    f.ls_all = Rms(model.Embed(LeastSquaresFit(model, all, truth)), truth);
    const Points none(3, 0);
    Points known_W(3, known.size());
    for (size_t k = 0; k < known.size(); ++k) known_W.col(k) = gp[k / 8].X_WG * Vec3(known_G.col(k));
    const Points t_vis = truth(Eigen::all, vis);
    auto fit = [&](tracking::LatticeFitter& F, const std::vector<int>& pts, const Points& t, const Points& kn, Points* s,
                   lattice::Rotations* R) {
      const tracking::LatticeFitResult r = F.Fit(pts, t, kn, s, R);
      REQUIRE(r.status != tracking::FitStatus::kSolveFailed);
      f.arap_it_max = std::max(f.arap_it_max, r.iterations);
      return Rms(model.Embed(*s), truth);
    };
    f.arap_all = fit(*fit_all, all, truth, none, &s_all, &R_all);
    f.arap_vis = fit(*fit_vis, vis, t_vis, none, &s_vis, &R_vis);
    f.vis_known = fit(*fit_known, vis, t_vis, known_W, &s_known, &R_known);
    for (int n = 0; n < 2; ++n) {
      tracking::Tracker& tr = n == 0 ? *clean : *noisy;
      const tracking::TrackResult r = tr.Track(scene.Cloud(n == 1), scene.X_WC().translation(), gp, &scene.View());
      (n == 0 ? f.clean : f.noisy) = Rms(tr.ObjectShape(), truth);
      if (n == 0) {
        f.clean_seen = Rms(tr.ObjectShape()(Eigen::all, vis), t_vis);
        tracking::NormalTransfer nt(model);
        Points n_c;
        nt.Apply(tr.LatticeShape(), tr.Normals().n_u, &n_c);
        double e2 = 0;
        for (int j : vis) e2 += std::pow(n_c.col(j).dot(tr.ObjectShape().col(j) - truth.col(j)), 2);
        f.seen_normal = std::sqrt(e2 / std::max<size_t>(vis.size(), 1));
      }
      f.ok_frames += r.status == tracking::TrackStatus::kOk;
      f.frames += 1;
    }
    last = f;
    max.ls_all = std::max(max.ls_all, f.ls_all);
    max.arap_all = std::max(max.arap_all, f.arap_all);
    max.arap_vis = std::max(max.arap_vis, f.arap_vis);
    max.vis_known = std::max(max.vis_known, f.vis_known);
    max.clean = std::max(max.clean, f.clean);
    max.clean_seen = std::max(max.clean_seen, f.clean_seen);
    max.seen_normal = std::max(max.seen_normal, f.seen_normal);
    max.noisy = std::max(max.noisy, f.noisy);
    max.arap_it_max = std::max(max.arap_it_max, f.arap_it_max);
    max.ok_frames += f.ok_frames;
    max.frames += f.frames;
  }
};

std::vector<std::array<int, 3>> Lattices(const std::string& name, const std::array<int, 3>& def) {
  if (name == "rope") return {def, {29, 3, 3}, {29, 5, 5}, {43, 5, 5}};
  if (name == "paper") return {def, {15, 11, 3}, {22, 16, 3}};
  return {def, {15, 4, 4}, {15, 7, 7}, {22, 7, 7}};
}

}  // namespace

TEST_CASE("Ground truth: representation floor of the lattice vs the tracked error", "[tracking][ground_truth][floor][slow]") {
  for (const auto& [name, c] : testing::GroundTruthCases()) {
    DYNAMIC_SECTION(name) {
      testing::GtScene scene(c);
      std::vector<std::unique_ptr<LatticeRun>> runs;
      for (const auto& n : Lattices(name, c.nodes))
        runs.push_back(std::make_unique<LatticeRun>(n, scene.RestPoints(), scene.Grippers()));
      const int frames = 16;
      Points truth;
      size_t visible = 0;
      for (int k = 0; k < frames; ++k) {
        scene.Advance(k);
        truth = scene.Truth();
        scene.Capture(k);
        const std::vector<int> vis = scene.VisibleSamples(truth);
        visible = vis.size();
        REQUIRE(vis.size() > 100);
        for (auto& r : runs) r->Frame(scene, truth, vis);
      }
      std::printf("[figures] floor %-5s final frame (%zu of %d samples visible), RMS [mm]; in () max over %d frames\n", name.c_str(),
                  visible, static_cast<int>(truth.cols()), frames);
      std::printf("[figures] floor %-5s lattice   | ls_all      | arap_all    | arap_vis    | vis_known   | tracked clean | seen (normal) | tracked noisy | ok/frames | floor it\n",
                  name.c_str());
      for (const auto& r : runs) {
        const Floors &l = r->last, &m = r->max;
        std::printf("[figures] floor %-5s %2dx%2dx%d  | %4.2f (%4.2f) | %4.2f (%4.2f) | %4.2f (%4.2f) | %4.2f (%4.2f) | %5.2f (%5.2f) | %4.2f (%4.2f) | %5.2f (%5.2f) | %3d/%3d | %d\n",
                    name.c_str(), r->nodes[0], r->nodes[1], r->nodes[2], 1e3 * l.ls_all, 1e3 * m.ls_all, 1e3 * l.arap_all,
                    1e3 * m.arap_all, 1e3 * l.arap_vis, 1e3 * m.arap_vis, 1e3 * l.vis_known, 1e3 * m.vis_known,
                    1e3 * l.clean, 1e3 * m.clean, 1e3 * l.clean_seen, 1e3 * l.seen_normal, 1e3 * l.noisy, 1e3 * m.noisy, m.ok_frames, m.frames, m.arap_it_max);
        // The least-squares floor is the minimum of the all-samples error over every lattice
        // shape: no prior and no tracker can go below it (up to its 1e-9 regulariser).
        CHECK(l.ls_all <= l.arap_all + 1e-7);
        CHECK(l.ls_all <= l.clean + 1e-7);
        CHECK(l.ls_all <= l.noisy + 1e-7);
      }
      // Negative control: the metric sees the deformation (the rest shape is far from the
      // truth), so a small floor is not an artefact of an easy scene.
      CHECK(Rms(scene.RestPoints(), truth) > 10 * runs[0]->last.ls_all);
    }
  }
}

TEST_CASE("Floor fit: a target the lattice can represent is reproduced exactly", "[tracking][floor]") {
  // Negative control for LeastSquaresFit: with the targets p = B s for a random s the floor
  // must vanish; with random targets it must not.
  Points p_u(3, 400);
  std::srand(5);
  p_u.setRandom();
  p_u.row(0) *= 0.2;
  p_u.row(1) *= 0.05;
  p_u.row(2) *= 0.02;
  lattice::LatticeOptions lo;
  lo.nodes = {8, 4, 3};
  const lattice::LatticeModel m = lattice::LatticeModel::Build(p_u, lo);
  Points s = m.RestNodes() + 0.01 * Points::Random(3, m.NumNodes());
  const Points target = m.Embed(s);
  std::vector<int> all(p_u.cols());
  for (int j = 0; j < p_u.cols(); ++j) all[j] = j;
  CHECK(Rms(m.Embed(LeastSquaresFit(m, all, target)), target) < 1e-9);
  const Points noise = target + 0.005 * Points::Random(3, p_u.cols());
  CHECK(Rms(m.Embed(LeastSquaresFit(m, all, noise)), noise) > 1e-3);
}
