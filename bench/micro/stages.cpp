// Per-stage kernels on synthetic inputs (perf.h): the bent-sheet scene and one timed call per
// controller stage, shared by `softbench perf` (scaling curves) and softbench_micro.
#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "softbench/bench/perf.h"
#include "softbench/common/camera.h"
#include "softbench/lattice/arap.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/servo.h"
#include "softbench/tracking/tracker.h"

namespace sb::bench {
namespace {

// FNV-1a over the bits of a matrix: old and new builds must print the same (bit-identical).
template <class M>
std::string BitsHash(const M& m) {
  uint64_t h = 1469598103934665603ull;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      unsigned char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
    }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}


double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

constexpr double kSheetX = 0.297, kSheetY = 0.210;

// A regular grid of ~n points on the sheet z = 0 (corners included, so every grid spans the
// same box and lattices built on different grids have the same nodes).
Points SheetGrid(int n) {
  const int my = std::max(2, static_cast<int>(std::lround(std::sqrt(n * kSheetY / kSheetX))));
  const int mx = std::max(2, static_cast<int>(std::lround(static_cast<double>(n) / my)));
  Points p(3, mx * my);
  for (int j = 0; j < my; ++j)
    for (int i = 0; i < mx; ++i)
      p.col(i + mx * j) = Vec3(-kSheetX / 2 + kSheetX * i / (mx - 1), -kSheetY / 2 + kSheetY * j / (my - 1), 0.0);
  return p;
}

// Z-buffered pinhole "render" of surface samples with D435-like depth noise σ(z) = σ06 (z/0.6)².
PointCloud RenderDepth(const Points& S, const CameraIntrinsics& K, const Isometry3& X_WC, unsigned seed) {
  const int W = K.width, H = K.height;
  std::vector<double> zbuf(W * H, std::numeric_limits<double>::infinity());
  PointCloud c;
  c.width = W;
  c.height = H;
  c.p_W = Points::Constant(3, W * H, std::numeric_limits<double>::quiet_NaN());
  const Isometry3 X_CW = X_WC.inverse();
  for (int j = 0; j < S.cols(); ++j) {
    const Vec3 p_C = X_CW * Vec3(S.col(j));
    if (p_C.z() <= K.near) continue;
    const Eigen::Vector2d uv = K.Project(p_C);
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (u < 0 || u >= W || v < 0 || v >= H) continue;
    const int k = v * W + u;
    if (p_C.z() < zbuf[k]) zbuf[k] = p_C.z(), c.p_W.col(k) = S.col(j);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Vec3 o = X_WC.translation();
  for (int k = 0; k < W * H; ++k) {
    if (!std::isfinite(zbuf[k])) continue;
    const double z = zbuf[k], dz = 0.0027 * (z / 0.6) * (z / 0.6) * gauss(rng);
    c.p_W.col(k) = o + (c.p_W.col(k) - o) * (1.0 + dz / z);
  }
  return c;
}

// The moved gripper poses at fraction a of the bend (the last gripper rotates about y by 0.6 a
// rad, moves 15 % of the span inwards and 10 % up; the others stay).
std::vector<Isometry3> MovedPoses(const std::vector<Isometry3>& X0, double a) {
  std::vector<Isometry3> X = X0;
  if (X.size() < 2) {  // one gripper: a rigid lift and tilt
    X[0].linear() = Eigen::AngleAxisd(0.3 * a, Vec3::UnitY()).toRotationMatrix();
    X[0].translation() += Vec3(0.0, 0.0, 0.03 * a);
    return X;
  }
  const double len = (X0.back().translation() - X0.front().translation()).norm();
  X.back().linear() = Eigen::AngleAxisd(0.6 * a, Vec3::UnitY()).toRotationMatrix();
  X.back().translation() += a * Vec3(-0.15 * len, 0.0, 0.10 * len);
  return X;
}

// ARAP equilibrium with every gripped node moved rigidly with its gripper.
void Equilibrium(const lattice::LatticeModel& model, const std::vector<std::vector<int>>& gripped,
                 const std::vector<Isometry3>& X0, const std::vector<Isometry3>& X, Points* s, lattice::Rotations* R) {
  std::vector<int> fixed;
  std::vector<Vec3> pos;
  for (size_t g = 0; g < gripped.size(); ++g)
    for (int n : gripped[g]) fixed.push_back(n), pos.push_back(X[g] * X0[g].inverse() * Vec3(model.RestNodes().col(n)));
  Points P(3, pos.size());
  for (size_t k = 0; k < pos.size(); ++k) P.col(k) = pos[k];
  lattice::ArapSolver solver(model, fixed);
  *s = model.RestNodes();
  lattice::ArapSolveOptions o;
  o.max_iterations = 3000;
  o.tolerance = 1e-10;
  solver.Solve(P, s, R, o);
}

struct Scene {
  lattice::LatticeModel model;
  std::vector<std::vector<int>> gripped;
  std::vector<Isometry3> X0, X_eq;
  Points s_prev, s_eq;  // lattice at 90 % and 100 % of the bend
  lattice::Rotations R_prev, R_eq;
  PointCloud cloud;
  CameraIntrinsics K;
  Isometry3 X_WC;
};

Scene BuildScene(const StageSceneSpec& spec) {
  lattice::LatticeOptions lo;
  lo.nodes = spec.lattice;
  lo.axes = Mat3::Identity();
  Scene sc{lattice::LatticeModel::Build(SheetGrid(spec.object_points), lo), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  // Grippers spread along x over the lattice's extent (MakeGrippers in servo_fixtures.h).
  const Points& su = sc.model.RestNodes();
  const Vec3 lo_n = su.rowwise().minCoeff(), hi_n = su.rowwise().maxCoeff();
  std::vector<Vec3> origins;
  for (int g = 0; g < spec.grippers; ++g) {
    const double t = spec.grippers == 1 ? 0.0 : static_cast<double>(g) / (spec.grippers - 1);
    Vec3 o = 0.5 * (lo_n + hi_n);
    o.x() = lo_n.x() + t * (hi_n.x() - lo_n.x());
    origins.push_back(o);
    Isometry3 X = Isometry3::Identity();
    X.translation() = o;
    sc.X0.push_back(X);
  }
  sc.gripped = servo::NearestNodes(su, origins, 8);
  sc.X_eq = MovedPoses(sc.X0, 1.0);
  Equilibrium(sc.model, sc.gripped, sc.X0, MovedPoses(sc.X0, 0.9), &sc.s_prev, &sc.R_prev);
  Equilibrium(sc.model, sc.gripped, sc.X0, sc.X_eq, &sc.s_eq, &sc.R_eq);
  // The camera sees the bent sheet: dense samples (~1.2 mm, finer than a pixel at 0.6 m)
  // embedded in the same lattice (same box: the grids share their corners).
  const lattice::LatticeModel dense = lattice::LatticeModel::Build(SheetGrid(248 * 176), lo);
  sc.K = CameraIntrinsics::D435_424x240();
  sc.X_WC = LookAt(Vec3(0.0, -0.25, 0.545), Vec3::Zero(), Vec3::UnitY());
  sc.cloud = RenderDepth(dense.Embed(sc.s_eq), sc.K, sc.X_WC, spec.seed);
  return sc;
}

tracking::RestNormals SheetNormals(int n) {
  tracking::RestNormals rn;
  rn.n_u = Points::Zero(3, n);
  rn.n_u.row(2).setOnes();
  rn.two_sided.assign(n, 1);
  return rn;
}

void TimeTracking(const Scene& sc, const StageOptions& o, std::vector<StageTiming>* out) {
  using namespace tracking;
  const lattice::LatticeModel& m = sc.model;
  const TrackerOptions to;
  const RestNormals rn = SheetNormals(m.NumPoints());
  const Vec3 eye = sc.X_WC.translation();
  const int reps = o.reps;
  // 1. crop + voxel grid (ROI of the projected box of the previous shape, as the tracker does).
  const Points p_prev = m.Embed(sc.s_prev);
  Aabb box = BoundingBox(p_prev);
  box.min.array() -= to.filter.margin;
  box.max.array() += to.filter.margin;
  const PixelRoi roi = ProjectBox(box, sc.X_WC, sc.K);
  CloudFilter filter;
  Points d_f;
  int n_f = 0;
  out->push_back({"filter", Measure(reps, [&] { n_f = filter.Apply(sc.cloud, box, to.filter.voxel, &d_f, &roi); }), ""});
  out->back().note = std::to_string(n_f) + " of " + std::to_string(sc.cloud.Size()) + " px";
  if (n_f < to.min_cloud_points) throw std::runtime_error("perf: synthetic cloud misses the sheet");
  // 2.–3. visible points of the previous shape, rigid ICP onto the filtered cloud (tree build included).
  NormalTransfer nt(m);
  Points n_c;
  nt.Apply(sc.s_prev, rn.n_u, &n_c);
  std::vector<int> vis;
  const int n_v = SelectVisible(p_prev, n_c, rn.two_sided, eye, &vis);
  Points src(3, n_v), src_n(3, n_v);
  for (int a = 0; a < n_v; ++a) src.col(a) = p_prev.col(vis[a]), src_n.col(a) = n_c.col(vis[a]);
  NeighbourIndex tree;
  IcpScratch icp_scratch;
  IcpResult icp;
  out->push_back({"icp", Measure(reps, [&] {
                    tree.Build(d_f, n_f, NeighbourIndex::kNearest);
                    icp = AlignRigid(src, &src_n, n_v, d_f, tree, to.icp, Isometry3::Identity(), &icp_scratch);
                  }),
                  ""});
  out->back().note = std::to_string(icp.iterations) + " it, " + std::to_string(icp.pairs) + " pairs";
  // 4. two-way correspondences.
  std::vector<int> matched;
  Points targets;
  CorrespondenceScratch cs;
  int n_a = 0;
  tree.Prepare(NeighbourIndex::kMutual);
  out->push_back({"correspondences", Measure(reps, [&] {
                    n_a = FindCorrespondences(p_prev, vis, d_f, n_f, tree, to.correspondences, &matched, &targets, &cs);
                  }),
                  ""});
  out->back().note = std::to_string(n_a) + " of " + std::to_string(n_v) + " visible matched, hash " + BitsHash(targets.leftCols(n_a));
  // The nearest-neighbour index on the correspondence workload (build over the cloud and over
  // the visible points, every visible point -> cloud, every cloud point -> visible): the grid
  // (NeighbourIndex::Nearest) against nanoflann's k-d tree (KNearest with k = 1), same answers.
  {
    Points pv(3, n_v);
    for (int a = 0; a < n_v; ++a) pv.col(a) = p_prev.col(vis[a]);
    NeighbourIndex ic, iv;
    long sum = 0;
    std::vector<int> nn(std::max(n_v, n_f)), nn2(n_f);
    MutualScratch scratch;
    int fallback = 0;
    for (int mode = 0; mode < 3; ++mode) {
      // nn_grid_batch: the same answers through NearestMutual (what the correspondences use:
      // one grid, over the cloud; the grid over the visible points only for its fallback).
      out->push_back({mode == 0 ? "nn_grid" : (mode == 1 ? "nn_kdtree" : "nn_grid_batch"), Measure(reps, [&] {
                        const unsigned q = mode == 0 ? NeighbourIndex::kNearest : NeighbourIndex::kKNearest;
                        if (mode != 2) ic.Build(d_f, n_f, q), iv.Build(pv, n_v, q);
                        int j;
                        double d2;
                        if (mode == 2) {
                          ic.Build(d_f, n_f, NeighbourIndex::kMutual);
                          fallback = ic.NearestMutual(pv, n_v, nn.data(), nn2.data(), &scratch);
                          for (int a = 0; a < n_v; ++a) sum += nn[a];
                          for (int k = 0; k < n_f; ++k) sum += nn2[k];
                          return;
                        }
                        for (int a = 0; a < n_v; ++a) sum += mode == 0 ? ic.Nearest(pv.col(a)) : (ic.KNearest(pv.col(a), 1, &j, &d2), j);
                        for (int k = 0; k < n_f; ++k) sum += mode == 0 ? iv.Nearest(d_f.col(k)) : (iv.KNearest(d_f.col(k), 1, &j, &d2), j);
                      }),
                      std::to_string(n_v + n_f) + " queries"});
    }
    out->back().note += ", " + std::to_string(fallback) + " fallback";
    // The batch must give the one-by-one answers (else the timings compare different work).
    ic.Prepare(NeighbourIndex::kNearest);
    ic.NearestMutual(pv, n_v, nn.data(), nn2.data(), &scratch);
    for (int a = 0; a < n_v; ++a)
      if (nn[a] != ic.Nearest(pv.col(a))) throw std::runtime_error("perf: NearestMutual differs (visible -> cloud)");
    iv.Build(pv, n_v);
    for (int k = 0; k < n_f; ++k)
      if (nn2[k] != iv.Nearest(d_f.col(k))) throw std::runtime_error("perf: NearestMutual differs (cloud -> visible)");
    if (sum < 0) throw std::runtime_error("perf: negative index");  // keeps the queries alive
  }
  // 5. ARAP flip-flop with the gripped nodes known (the tracker's deformation step).
  LatticeFitter fitter(m, to.fit);
  std::vector<int> known;
  for (const auto& g : sc.gripped) known.insert(known.end(), g.begin(), g.end());
  fitter.SetKnownNodes(known);
  const std::vector<int>& kn = fitter.KnownNodes();
  Points known_pos(3, kn.size());
  for (size_t k = 0; k < kn.size(); ++k) known_pos.col(k) = sc.s_eq.col(kn[k]);
  Points s;
  lattice::Rotations R;
  LatticeFitResult fit;
  out->push_back({"arap", Measure(reps, [&] { fit = fitter.Fit(matched, targets, known_pos, &s, &R); }, [&] { s = sc.s_prev; }),
                  ""});
  char fit_note[96];
  std::snprintf(fit_note, sizeof fit_note, "%d flip-flop it, %s (factor %.3f ms, iterations %.3f ms)", fit.iterations,
                ToString(fit.status), fit.factor_ms, fit.iterate_ms);
  out->back().note = fit_note;
  // The whole tracker frame (grippers known, as in the episodes: their rigid fit replaces ICP).
  Tracker tracker(m, to, Isometry3::Identity(), &rn);
  for (size_t g = 0; g < sc.gripped.size(); ++g) tracker.SetKnownNodes(static_cast<int>(g), sc.gripped[g], sc.X0[g]);
  std::vector<GripperPose> poses;
  for (size_t g = 0; g < sc.X_eq.size(); ++g) poses.push_back({static_cast<int>(g), sc.X_eq[g]});
  const CameraView view{sc.K, sc.X_WC};
  TrackResult tr;
  out->push_back({"tracking", Measure(reps, [&] { tr = tracker.Track(sc.cloud, eye, poses, &view); },
                                      [&] { tracker.Reset(sc.s_prev); }),
                  ""});
  out->back().note = std::string(ToString(tr.status)) + ", " + std::to_string(tr.cloud_points) + " cloud pts, " +
                     std::to_string(tr.matched_points) + " matched, hash " + BitsHash(tracker.LatticeShape());
  if (tr.status == TrackStatus::kTrackingLost || tr.status == TrackStatus::kSolveFailed)
    throw std::runtime_error("perf: synthetic tracking failed: " + tr.reason);
}

void TimeServo(const Scene& sc, const StageOptions& o, std::vector<StageTiming>* out) {
  using namespace servo;
  const NodePartition p = MakePartition(sc.model, sc.gripped, {}, true);
  JacobianInput in;
  in.s = &sc.s_eq;
  in.R = &sc.R_eq;
  in.X_WG = sc.X_eq;
  JacobianOptions jo;
  jo.exact.factorization = ExactFactorizationFromString(o.factorization, "perf.factorization");
  for (const std::string& name : o.jacobians) {
    std::unique_ptr<JacobianProvider> J;
    if (name == "exact_sp") {
      ExactJacobianOptions eo = jo.exact;
      eo.compute_jsg = false;
      J = MakeExactJacobian(sc.model, p, eo);
    } else if (name == "numeric_sp") {
      NumericJacobianOptions no;
      no.per_node = false;
      J = MakeNumericJacobian(sc.model, p, no);
    } else {
      J = MakeJacobian(name, sc.model, p, jo);
    }
    const bool numeric = servo::JacobianHas(StageJacobianVariant(name), servo::kNumericSolve);
    JacobianResult r;
    const Timing t = Measure(numeric ? o.reps_numeric : o.reps, [&] { r = J->Compute(in); }, {}, numeric ? 0 : 1);
    out->push_back({"jacobian_" + name, t, r.status == JacobianStatus::kOk ? "" : ToString(r.status)});
    ExactSolveStats es;
    if (GetExactSolveStats(*J, &es)) out->back().note += (out->back().note.empty() ? "" : ", ") + std::string(es.factorization);
  }
  if (!o.servo) return;
  ExactJacobianOptions eo = jo.exact;
  eo.compute_jsg = false;
  const JacobianResult J = MakeExactJacobian(sc.model, p, eo)->Compute(in);
  const Points target = sc.model.RestNodes();
  Eigen::VectorXd e(3 * p.servoed.size());
  for (size_t a = 0; a < p.servoed.size(); ++a) e.segment<3>(3 * a) = sc.s_eq.col(p.servoed[a]) - target.col(p.servoed[a]);
  ControlCommand cmd;
  out->push_back({"control", Measure(o.reps, [&] { cmd = ComputeCommand(J.J_sp, e, 1.0, ControlOptions{}); }),
                  cmd.singular ? "singular" : ""});
  ServoOptions so;
  so.jacobian_options = jo;
  ShapeServo servo(sc.model, p, so);
  ServoInput si;
  si.s = &sc.s_eq;
  si.R = &sc.R_eq;
  si.X_WG = sc.X_eq;
  si.target = &target;
  ServoResult sr;
  out->push_back({"servo_step", Measure(o.reps, [&] { sr = servo.Step(si); }), ToString(sr.status)});
}

}  // namespace

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Timing Measure(int reps, const std::function<void()>& body, const std::function<void()>& setup, int warmup) {
  if (reps < 1) throw std::invalid_argument("perf: reps = " + std::to_string(reps) + ": must be >= 1");
  for (int k = 0; k < warmup; ++k) {
    if (setup) setup();
    body();
  }
  std::vector<double> cpu, wall;
  for (int k = 0; k < reps; ++k) {
    if (setup) setup();
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = CpuMs();
    body();
    cpu.push_back(CpuMs() - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
  }
  return {Median(cpu), Median(wall), reps};
}

void StageSceneSpec::Validate() const {
  auto bad = [](const std::string& f, const std::string& v, const char* why) {
    throw std::invalid_argument("perf." + f + " = " + v + ": " + why);
  };
  if (object_points < 16 || object_points > 200000) bad("object_points", std::to_string(object_points), "must be in [16, 200000]");
  for (int a = 0; a < 3; ++a)
    if (lattice[a] < 2 || lattice[a] > 64) bad("lattice[" + std::to_string(a) + "]", std::to_string(lattice[a]), "must be in [2, 64]");
  if (grippers < 1 || grippers > 4) bad("grippers", std::to_string(grippers), "must be in [1, 4]");
}

std::vector<std::string> StageJacobianNames() {
  std::vector<std::string> n;
  for (const auto& v : servo::kJacobianVariants) {
    if (v.Has(servo::kRunnerProvided)) continue;
    n.emplace_back(v.name);
    if (n.back() == "exact" || n.back() == "numeric") n.push_back(n.back() + "_sp");
  }
  return n;
}

std::string StageJacobianVariant(const std::string& stage_name) {
  const std::string base =
      stage_name.size() > 3 && stage_name.ends_with("_sp") ? stage_name.substr(0, stage_name.size() - 3) : stage_name;
  return servo::FindJacobianVariant(base) ? base : "";
}

std::vector<StageTiming> RunStages(const StageSceneSpec& spec, const StageOptions& options) {
  spec.Validate();
  const auto names = StageJacobianNames();
  for (const auto& j : options.jacobians)
    if (std::find(names.begin(), names.end(), j) == names.end())
      throw std::invalid_argument("perf.jacobians: unknown variant '" + j + "'");
  if (options.reps < 1 || options.reps_numeric < 1)
    throw std::invalid_argument("perf.reps = " + std::to_string(std::min(options.reps, options.reps_numeric)) + ": must be >= 1");
  const Scene sc = BuildScene(spec);
  std::vector<StageTiming> out;
  if (options.tracking) TimeTracking(sc, options, &out);
  TimeServo(sc, options, &out);
  return out;
}

}  // namespace sb::bench
