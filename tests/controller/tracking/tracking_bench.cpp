// tracking_bench: per-stage tracking cost on rope (15×3×3), sheet (8×8×3) and volume
// (8×4×4), and sparse-backend timings at 15×3×3, 8×8×3, 8×4×4 and 16×16×6.
// Single thread, std::chrono medians. Clouds are rendered beforehand (synthetic camera,
// D435-level noise, a ping-pong bend/twist sequence) so only the tracker is timed.
//   tracking_bench [--frames N] [--reps R] [--smoke] [--no-backends] [--dump FILE]
// --dump writes every frame's s^c and R_i (doubles, native order) so that two builds can be
// compared for equality up to round-off (e.g. an optimised flip-flop against the old one).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "softbench/lattice/sparse_backend.h"
#include "tracking_script.h"

using namespace sb;
using namespace sb::tracking;
using Clock = std::chrono::steady_clock;

namespace {

// Thread CPU time [ms]: on the shared 2-core CI box wall time includes preemption by other
// processes, which inflates a whole-frame median far more than the short per-stage ones.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

FILE* g_dump = nullptr;

void BenchTracking(const sb::testing::ObjectFixture& f, int frames, int seq, const TrackerOptions& base) {
  const lattice::LatticeModel model = lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
  sb::testing::ScriptOptions o = sb::testing::DefaultScript(f.name);
  const Points dense = sb::testing::DenseSurface(f.name);
  const auto cam = sb::testing::DefaultCamera();
  // Ping-pong sequence: deformation 0 -> 1 -> 0 over 2·seq frames, cycled.
  std::vector<PointCloud> clouds;
  for (int k = 0; k < 2 * seq; ++k) {
    const double a = k < seq ? static_cast<double>(k) / seq : 2.0 - static_cast<double>(k) / seq;
    const sb::testing::BendTwist phi{a * o.bend, a * o.twist};
    const Points dW = sb::testing::ObjectPose(o, 0) * phi.Apply(dense);
    sb::testing::SensorNoise noise;
    noise.sigma_at_06 = 0.0027;
    clouds.push_back(cam.Render({&dW}, noise, 100 + k));
  }
  for (int variant = 0; variant < 2; ++variant) {
    TrackerOptions to = base;
    to.fit.system = variant == 0 ? TrackingSystem::kSymmetric : TrackingSystem::kPaper;
    Tracker tr(model, to, sb::testing::ObjectPose(o, 0));
    const CameraView view{cam.K(), cam.X_WC()};
    std::vector<double> filt, vis, icp, corr, def, total, cpu, icp_it, ff_it, npts, nmatch;
    int lost = 0;
    for (int k = 0; k < frames; ++k) {
      const double c0 = CpuMs();
      const TrackResult r = tr.Track(clouds[k % clouds.size()], cam.Centre(), {}, &view);
      cpu.push_back(CpuMs() - c0);
      if (g_dump) {
        const Points& s = tr.LatticeShape();
        std::fwrite(s.data(), sizeof(double), s.size(), g_dump);
        for (const Mat3& Ri : tr.NodeRotations()) std::fwrite(Ri.data(), sizeof(double), 9, g_dump);
      }
      if (r.status == TrackStatus::kTrackingLost || r.status == TrackStatus::kSolveFailed) ++lost;
      filt.push_back(r.ms.filter), vis.push_back(r.ms.visibility), icp.push_back(r.ms.icp);
      corr.push_back(r.ms.correspondences), def.push_back(r.ms.deformation), total.push_back(r.ms.total);
      icp_it.push_back(r.icp_iterations), ff_it.push_back(r.flipflop_iterations);
      npts.push_back(r.cloud_points), nmatch.push_back(r.matched_points);
    }
    std::printf("%-7s %-9s %2dx%2dx%2d n=%4d | filter %.3f  vis %.3f  icp %.3f  corr %.3f  deform %.3f | total %.3f ms"
                " wall, %.3f ms CPU (%.0f FPS CPU) | icp %2.0f it, ff %2.0f it, %4.0f cloud pts, %4.0f matched, lost %d/%d\n",
                f.name.c_str(), ToString(to.fit.system), f.nodes[0], f.nodes[1], f.nodes[2], model.NumPoints(),
                Median(filt), Median(vis), Median(icp), Median(corr), Median(def), Median(total), Median(cpu), 1e3 / Median(cpu),
                Median(icp_it), Median(ff_it), Median(npts), Median(nmatch), lost, frames);
  }
}

void BenchBackends(const std::array<int, 3>& nodes, int reps) {
  // A box of surface points filling the lattice; all points matched to a bent copy.
  const sb::testing::ObjectFixture f = sb::testing::Volume(Vec3(0.30, 0.20, 0.08), 0.01);
  lattice::LatticeOptions lo;
  lo.nodes = nodes;
  const lattice::LatticeModel m = lattice::LatticeModel::Build(f.p_u, lo);
  std::vector<int> matched;
  for (int j = 0; j < m.NumPoints(); j += 2) matched.push_back(j);  // half: Γ mixed
  Points targets(3, matched.size());
  const sb::testing::BendTwist phi{1.0, 0.5};
  for (size_t a = 0; a < matched.size(); ++a) targets.col(a) = phi.Apply(Vec3(f.p_u.col(matched[a])));
  struct Case {
    TrackingSystem sys;
    SparseBackend be;
  };
  const Case cases[] = {{TrackingSystem::kSymmetric, SparseBackend::kEigenLdlt}, {TrackingSystem::kSymmetric, SparseBackend::kCholmod},
                        {TrackingSystem::kSymmetric, SparseBackend::kEigenLu},   {TrackingSystem::kSymmetric, SparseBackend::kKlu},
                        {TrackingSystem::kSymmetric, SparseBackend::kUmfpack},   {TrackingSystem::kPaper, SparseBackend::kEigenLu},
                        {TrackingSystem::kPaper, SparseBackend::kKlu},           {TrackingSystem::kPaper, SparseBackend::kUmfpack}};
  for (const Case& c : cases) {
    LatticeFitOptions o;
    o.system = c.sys;
    o.backend = c.be;
    o.max_iterations = 6;  // the paper's 5–8 flip-flop iterations
    o.tolerance = 1e-15;
    LatticeFitter fitter(m, o);
    std::vector<double> fac, it, tot;
    for (int r = 0; r < reps; ++r) {
      Points s = m.RestNodes();
      lattice::Rotations R;
      const auto t0 = Clock::now();
      const LatticeFitResult res = fitter.Fit(matched, targets, Points(3, 0), &s, &R);
      tot.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      fac.push_back(res.factor_ms);
      it.push_back(res.iterate_ms / std::max(1, res.iterations));
    }
    // Solve alone (3 RHS) through the backend interface, factor reused.
    auto solver = MakeSparseSolver(c.be, c.sys == TrackingSystem::kSymmetric);
    Eigen::SparseMatrix<double> A = m.Laplacian();
    for (int i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += 1.0;  // SPD, same pattern
    solver->Analyze(A);
    solver->Factorize(A);
    Eigen::MatrixXd b = Eigen::MatrixXd::Random(A.rows(), 3), x;
    std::vector<double> sol;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = Clock::now();
      solver->Solve(b, &x);
      sol.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    std::printf("  %2dx%2dx%2d (%4d nodes) %-9s %-10s | assemble+factor %.4f  solve(3 rhs) %.4f  per flip-flop it %.4f  fit(6 it) %.4f ms\n",
                nodes[0], nodes[1], nodes[2], m.NumNodes(), ToString(c.sys), ToString(c.be), Median(fac), Median(sol),
                Median(it), Median(tot));
  }
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300, reps = 200, seq = 30;
  bool smoke = false, backends = true;
  TrackerOptions base;  // the defaults, with the ablation flags below applied
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--frames") && a + 1 < argc) frames = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--reps") && a + 1 < argc) reps = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--smoke")) smoke = true;
    else if (!std::strcmp(argv[a], "--no-backends")) backends = false;
    else if (!std::strcmp(argv[a], "--dump") && a + 1 < argc) {
      g_dump = std::fopen(argv[++a], "wb");
      if (!g_dump) return std::fprintf(stderr, "tracking_bench: cannot write %s\n", argv[a]), 2;
    }
    else if (!std::strcmp(argv[a], "--cold-rotations")) base.fit.warm_rotations = false;
    else if (!std::strcmp(argv[a], "--energy-tol") && a + 1 < argc) base.fit.energy_tolerance = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--ff-tol") && a + 1 < argc) base.fit.tolerance = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--ff-max") && a + 1 < argc) base.fit.max_iterations = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--anderson") && a + 1 < argc) base.fit.anderson_depth = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--icp-max") && a + 1 < argc) base.icp.max_iterations = std::atoi(argv[++a]);
    else if (!std::strcmp(argv[a], "--icp-tol") && a + 1 < argc) base.icp.tolerance = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--rounds") && a + 1 < argc) base.correspondence_rounds = std::atoi(argv[++a]);
    else {
      std::fprintf(stderr, "usage: tracking_bench [--frames N] [--reps R] [--smoke] [--no-backends] [--dump FILE] [--cold-rotations] [--energy-tol X]"
                   " [--ff-tol M] [--ff-max N] [--anderson D] [--icp-max N] [--icp-tol M] [--rounds N]\n");
      return 2;
    }
  }
  if (smoke) frames = 5, reps = 3, seq = 3;
  std::printf("tracking per frame, medians over %d frames (single thread):\n", frames);
  for (const auto& f : sb::testing::AllObjects()) BenchTracking(f, frames, seq, base);
  if (g_dump) std::fclose(g_dump);
  if (!backends) return 0;
  std::printf("sparse backends, medians over %d reps:\n", reps);
  const std::vector<std::array<int, 3>> sizes =
      smoke ? std::vector<std::array<int, 3>>{{4, 3, 3}} : std::vector<std::array<int, 3>>{{15, 3, 3}, {8, 8, 3}, {8, 4, 4}, {16, 16, 6}};
  for (const auto& n : sizes) BenchBackends(n, reps);
  return 0;
}
