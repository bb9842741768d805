// Unit tests of the tracking stages on their own: filter, normals/visibility, ICP,
// correspondences, lattice fit (both systems, all backends).
#include <catch2/catch.hpp>
#include <random>

#include "object_fixtures.h"
#include "softbench/tracking/cloud_filter.h"
#include "softbench/tracking/correspondences.h"
#include "softbench/tracking/neighbour_index.h"
#include "softbench/tracking/lattice_fit.h"
#include "softbench/tracking/rigid_icp.h"
#include "softbench/tracking/surface_normals.h"
#include "synthetic_scene.h"

using namespace sb;
using namespace sb::tracking;
using sb::testing::ObjectFixture;

namespace {

Points RandomPoints(int n, uint32_t seed, double scale = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Points P(3, n);
  for (int j = 0; j < n; ++j) P.col(j) = Vec3(u(rng), u(rng), u(rng));
  return P;
}

}  // namespace

TEST_CASE("k-d tree nearest neighbours equal brute force", "[tracking][kdtree]") {
  const Points P = RandomPoints(500, 1);
  const Points Q = RandomPoints(200, 2);
  NeighbourIndex tree;
  tree.Build(P);
  int mismatches = 0;
  for (int q = 0; q < Q.cols(); ++q) {
    Eigen::Index best;
    (P.colwise() - Q.col(q)).colwise().squaredNorm().minCoeff(&best);
    double d2;
    if (tree.Nearest(Q.col(q), &d2) != best) ++mismatches;
    CHECK(d2 == Approx((P.col(best) - Q.col(q)).squaredNorm()));
  }
  CHECK(mismatches == 0);
  // Only the first 10 columns: the answer must come from them.
  tree.Build(P, 10);
  CHECK(tree.Nearest(Q.col(0)) < 10);
  tree.Build(P, 0);
  CHECK(tree.Nearest(Q.col(0)) == -1);
}

TEST_CASE("Crop box and voxel grid match a brute-force reference", "[tracking][filter]") {
  PointCloud c;
  c.p_W = RandomPoints(4000, 3, 0.2);
  c.p_W.col(7).setConstant(std::nan(""));
  Aabb box;
  box.min = Vec3(-0.1, -0.05, -0.2);
  box.max = Vec3(0.1, 0.15, 0.0);
  // No voxel grid: exactly the finite points inside the box.
  const Points crop = CropAndVoxelize(c, box, 0.0);
  int inside = 0;
  for (int k = 0; k < c.Size(); ++k) inside += c.p_W.col(k).allFinite() && box.Contains(c.p_W.col(k));
  CHECK(crop.cols() == inside);
  for (int k = 0; k < crop.cols(); ++k) CHECK(box.Contains(crop.col(k)));
  // Voxel grid: one centroid per occupied voxel (voxel index relative to the box corner).
  const double vox = 0.02;
  const Points v = CropAndVoxelize(c, box, vox);
  std::map<std::array<long, 3>, std::pair<Vec3, int>> ref;  // value-initialised below
  for (int k = 0; k < c.Size(); ++k) {
    const Vec3 p = c.p_W.col(k);
    if (!p.allFinite() || !box.Contains(p)) continue;
    const std::array<long, 3> key = {long((p.x() - box.min.x()) / vox), long((p.y() - box.min.y()) / vox),
                                     long((p.z() - box.min.z()) / vox)};
    auto it = ref.find(key);
    if (it == ref.end()) it = ref.emplace(key, std::make_pair(Vec3::Zero().eval(), 0)).first;
    auto& e = it->second;
    e.first += p;
    ++e.second;
  }
  REQUIRE(v.cols() == static_cast<Eigen::Index>(ref.size()));
  double err = 0;
  for (int k = 0; k < v.cols(); ++k) {
    const Vec3 p = v.col(k);
    const std::array<long, 3> key = {long((p.x() - box.min.x()) / vox), long((p.y() - box.min.y()) / vox),
                                     long((p.z() - box.min.z()) / vox)};
    REQUIRE(ref.count(key) == 1);
    err = std::max(err, (ref[key].first / ref[key].second - p).norm());
  }
  CHECK(err < 1e-12);
  // Empty box -> nothing.
  CHECK(CropAndVoxelize(c, Aabb{}, vox).cols() == 0);
}

TEST_CASE("Pixel ROI path of the filter equals the full scan", "[tracking][filter]") {
  const ObjectFixture f = sb::testing::Volume();
  const auto cam = sb::testing::DefaultCamera();
  const Points dense = sb::testing::DenseSurface("volume");
  const PointCloud cloud = cam.Render({&dense});
  Aabb box = BoundingBox(f.p_u);
  box.min.array() -= 0.01;
  box.max.array() += 0.01;
  CloudFilter fa, fb;
  Points a, b;
  const PixelRoi roi = ProjectBox(box, cam.X_WC(), cam.K());
  CHECK((roi.u1 - roi.u0) * (roi.v1 - roi.v0) < cloud.Size() / 4);
  const int na = fa.Apply(cloud, box, 0.005, &a);
  const int nb = fb.Apply(cloud, box, 0.005, &b, &roi);
  REQUIRE(na > 100);
  REQUIRE(na == nb);
  CHECK((a.leftCols(na) - b.leftCols(nb)).cwiseAbs().maxCoeff() < 1e-15);
  // Negative control: a ROI that misses part of the object loses points.
  PixelRoi half = roi;
  half.u1 = (roi.u0 + roi.u1) / 2;
  CHECK(fb.Apply(cloud, box, 0.005, &b, &half) < na);
}

TEST_CASE("Estimated rest normals match the fixtures' outward normals", "[tracking][normals]") {
  for (const ObjectFixture& f : sb::testing::AllObjects()) {
    DYNAMIC_SECTION(f.name) {
      const RestNormals rn = EstimateRestNormals(f.p_u);
      int wrong_sign = 0, two_sided = 0, off_axis = 0;
      for (int j = 0; j < f.p_u.cols(); ++j) {
        const double c = rn.n_u.col(j).dot(f.n_u.col(j));
        if (rn.two_sided[j]) ++two_sided;
        else if (c < 0) ++wrong_sign;
        if (std::abs(c) < 0.8) ++off_axis;  // edges/rims are legitimately blended
      }
      const double n = static_cast<double>(f.p_u.cols());
      if (f.two_sided) {
        CHECK(two_sided == f.p_u.cols());
      } else {
        CHECK(two_sided == 0);
        CHECK(wrong_sign / n < 0.02);
      }
      CHECK(off_axis / n < 0.35);
    }
  }
}

TEST_CASE("Normals follow the lattice: rigid motion rotates them, visibility faces the camera", "[tracking][normals]") {
  const ObjectFixture f = sb::testing::Volume();
  const lattice::LatticeModel m = lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
  NormalTransfer nt(m);
  const Isometry3 X = sb::testing::SomePose();
  Points n_c;
  nt.Apply(X * m.RestNodes(), f.n_u, &n_c);
  CHECK((n_c - X.linear() * f.n_u).cwiseAbs().maxCoeff() < 1e-12);
  // A stretch along x leaves x-normals along x and tilts nothing else (F^{-T} n).
  Points s = m.RestNodes();
  s.row(0) *= 2.0;
  nt.Apply(s, f.n_u, &n_c);
  CHECK((n_c - f.n_u).cwiseAbs().maxCoeff() < 1e-12);
  // A shear x += 0.5 z (in the lattice frame, which is the fixture frame up to signs) keeps
  // the z-faces' normals and tilts the +x face's normal to (1, 0, −0.5)/|·| (F^{-T} n).
  const Mat3 A = m.FrameUL().linear();
  Mat3 F = Mat3::Identity();
  F(0, 2) = 0.5;
  s = (A * F * A.transpose()) * m.RestNodes();
  nt.Apply(s, f.n_u, &n_c);
  const Vec3 nx = (A * F.inverse().transpose() * A.transpose() * Vec3::UnitX()).normalized();
  int tested = 0;
  for (int j = 0; j < f.p_u.cols(); ++j)
    if (f.n_u(0, j) > 0.5) {
      CHECK((n_c.col(j) - nx).norm() < 1e-12);
      ++tested;
    }
  CHECK(tested > 10);
  CHECK((nx - Vec3::UnitX()).norm() > 0.1);  // the check above is not vacuous
  // Visibility from a camera above (+z): the top face is visible, the bottom is not.
  std::vector<int> vis;
  SelectVisible(f.p_u, f.n_u, std::vector<uint8_t>(f.p_u.cols(), 0), Vec3(0, 0, 1), &vis);
  int top = 0, bottom = 0;
  for (int j : vis) top += f.n_u(2, j) > 0.5, bottom += f.n_u(2, j) < -0.5;
  CHECK(top > 0);
  CHECK(bottom == 0);
}

TEST_CASE("Rigid ICP recovers a known motion with both metrics", "[tracking][icp]") {
  const ObjectFixture f = sb::testing::Volume();
  Isometry3 X = Isometry3::Identity();
  // Within the basin of point-to-point ICP on this 1 cm grid (larger offsets alias).
  X.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180, Vec3(0.2, 1, 0.3).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.004, -0.003, 0.002);
  const Points dst = X * f.p_u;
  NeighbourIndex tree;
  tree.Build(dst);
  for (IcpMetric metric : {IcpMetric::kPointToPoint, IcpMetric::kPointToPlane}) {
    IcpOptions o;
    o.metric = metric;
    o.max_iterations = 100;
    o.tolerance = 1e-9;
    const IcpResult r = AlignRigid(f.p_u, &f.n_u, f.p_u.cols(), dst, tree, o);
    INFO("metric " << static_cast<int>(metric) << " iterations " << r.iterations);
    CHECK(r.ok);
    CHECK(r.converged);
    CHECK((r.X.matrix() - X.matrix()).cwiseAbs().maxCoeff() < 1e-7);
    CHECK(r.rmse < 1e-6);
    // Negative control: a single iteration is not enough.
    o.max_iterations = 1;
    const IcpResult r1 = AlignRigid(f.p_u, &f.n_u, f.p_u.cols(), dst, tree, o);
    CHECK((r1.X.translation() - X.translation()).norm() > 1e-4);
  }
  // Too few pairs within max_distance: not ok, identity kept.
  IcpOptions o;
  o.max_distance = 1e-4;
  const IcpResult bad = AlignRigid(f.p_u, &f.n_u, f.p_u.cols(), dst, tree, o);
  CHECK_FALSE(bad.ok);
  CHECK(bad.X.matrix().allFinite());
}

// Why RecoveryOptions::icp.point_weight 0.3 / 1 / 3 gave the same start-offset figures on the
// sheet: on a flat source (coplanar points, one normal) the point-to-plane step
// decouples exactly — the normal DOFs (v_n, tilt) move points only along n, the tangential
// ones (in-plane v, spin) only within the plane — so the point-to-point weight scales the two
// blocks separately and the step, hence the whole ICP, does not depend on it (> 0). Negative
// control: on the volume (normals in 3 directions) the weight does change the result.
TEST_CASE("Rigid ICP: the point-to-point weight is inert on a flat sheet, not on a volume", "[tracking][icp]") {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(4.0 * M_PI / 180, Vec3(0.2, -0.3, 1).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.006, -0.004, 0.003);
  for (const ObjectFixture& f : {sb::testing::Sheet(), sb::testing::Volume()}) {
    // Target: a denser sample of the same surface, moved (no point coincides with a source point).
    const Points dst = X * sb::testing::DenseSurface(f.name);
    NeighbourIndex tree;
    tree.Build(dst);
    auto run = [&](double mu) {
      IcpOptions o;
      o.max_iterations = 4;  // not converged: the step itself is compared
      o.point_weight = mu;
      o.max_points = 0;
      return AlignRigid(f.p_u, &f.n_u, f.p_u.cols(), dst, tree, o);
    };
    const IcpResult a = run(1.0), b = run(3.0), z = run(0.0);
    const double d_ab = (a.X.matrix() - b.X.matrix()).cwiseAbs().maxCoeff();
    const double d_az = (a.X.matrix() - z.X.matrix()).cwiseAbs().maxCoeff();
    std::printf("[figures] ICP point_weight 1 vs 3 on the %s: max |dX| %.2e (1 vs 0: %.2e)\n", f.name.c_str(), d_ab, d_az);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    if (f.name == "sheet") {
      CHECK(d_ab < 1e-9);
      CHECK(d_az > 1e-5);  // but 0 differs: no tangential term at all
    } else {
      CHECK(d_ab > 1e-5);
    }
  }
}

TEST_CASE("Two-way correspondences follow the paper's averaging", "[tracking][correspondences]") {
  // Object points on a line at x = 0, 1, 2 (cm); cloud points chosen by hand.
  Points p(3, 3);
  p << 0, 0.01, 0.02, 0, 0, 0, 0, 0, 0;
  Points d(3, 4);
  d << 0.001, 0.003, 0.012, 0.2, 0, 0, 0.001, 0, 0, 0, 0, 0;
  NeighbourIndex tree;
  tree.Build(d, -1, NeighbourIndex::kMutual);
  CorrespondenceOptions o;
  o.max_distance = 0.005;
  std::vector<int> visible = {0, 1, 2}, matched;
  Points targets;
  CorrespondenceScratch sc;
  const int na = FindCorrespondences(p, visible, d, 4, tree, o, &matched, &targets, &sc);
  // Point 0: NN d0 = (1,0,0)mm; cloud points choosing 0: d0, d1 -> mean (2,0,0)mm; target (1.5, 0, 0)mm.
  // Point 1: NN d2 (12, 1, 0)mm; chosen by d2 only; target = d2.
  // Point 2: NN d2 -> (12,1,0)mm, 8 mm away, nothing chose it (d3 chose 2!). d3 = 200 mm chose 2:
  //   average (12+200)/2 = 106 mm -> rejected.
  REQUIRE(na == 2);
  CHECK(matched == std::vector<int>{0, 1});
  CHECK((targets.col(0) - Vec3(0.0015, 0.0, 0.0)).norm() < 1e-12);
  CHECK((targets.col(1) - Vec3(0.012, 0.001, 0.0)).norm() < 1e-12);
}

namespace {

struct FitCase {
  ObjectFixture f;
  lattice::LatticeModel m;
  std::vector<int> matched;
  Points targets;
};

// All points matched to a bent version of themselves.
FitCase MakeFitCase(const ObjectFixture& f) {
  FitCase c{f, lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f)), {}, {}};
  for (int j = 0; j < f.p_u.cols(); ++j) c.matched.push_back(j);
  c.targets = sb::testing::BendTwist{1.0, 0.5}.Apply(f.p_u);
  return c;
}

// Fits c's targets from the rest lattice with options o (no known nodes); s receives the nodes.
LatticeFitResult FitFromRest(const FitCase& c, const LatticeFitOptions& o, Points* s) {
  LatticeFitter fitter(c.m, o);
  *s = c.m.RestNodes();
  lattice::Rotations R;
  return fitter.Fit(c.matched, c.targets, Points(3, 0), s, &R);
}

}  // namespace

TEST_CASE("Lattice fit: rest shape is a fixed point, rigid targets give a rigid lattice", "[tracking][fit]") {
  for (const ObjectFixture& f : sb::testing::AllObjects())
    for (TrackingSystem sys : {TrackingSystem::kPaper, TrackingSystem::kSymmetric})
      for (bool fast : {true, false}) {
        DYNAMIC_SECTION(f.name << " " << ToString(sys) << (fast ? " fast-rot" : " svd-rot")) {
          const lattice::LatticeModel m = lattice::LatticeModel::Build(f.p_u, sb::testing::DefaultOptions(f));
          LatticeFitOptions o;
          o.system = sys;
          o.fast_rotations = fast;
          o.gamma_matched = 0.1;  // the paper's Γ: the two systems differ
          o.tolerance = 1e-12;
          o.max_iterations = 1000;
          LatticeFitter fitter(m, o);
          std::vector<int> matched;
          for (int j = 0; j < f.p_u.cols(); j += 3) matched.push_back(j);  // a subset: Γ is mixed
          Points targets(3, matched.size());
          for (size_t a = 0; a < matched.size(); ++a) targets.col(a) = f.p_u.col(matched[a]);
          Points s = m.RestNodes();
          lattice::Rotations R;
          const LatticeFitResult r = fitter.Fit(matched, targets, Points(3, 0), &s, &R);
          CHECK(r.status == FitStatus::kConverged);
          CHECK((s - m.RestNodes()).cwiseAbs().maxCoeff() < 1e-12);
          // Rigidly moved targets from the rest start: the lattice must follow rigidly.
          const Isometry3 X = sb::testing::SomePose(0.3, Vec3(0.02, 0.01, -0.03));
          const Points tX = X * targets;
          const LatticeFitResult r2 = fitter.Fit(matched, tX, Points(3, 0), &s, &R);
          CHECK(r2.status == FitStatus::kConverged);
          CHECK((s - X * m.RestNodes()).cwiseAbs().maxCoeff() < 1e-9);
          for (const Mat3& Ri : R) CHECK((Ri - X.linear()).cwiseAbs().maxCoeff() < 1e-9);
        }
      }
}

TEST_CASE("Lattice fit: all backends agree; paper = symmetric iff Γ is uniform", "[tracking][fit]") {
  FitCase c = MakeFitCase(sb::testing::Rope());
  // Only the first half of the points matched, so Γ differs across the lattice.
  c.matched.resize(c.matched.size() / 2);
  auto run = [&](TrackingSystem sys, SparseBackend be, double gm) {
    LatticeFitOptions o;
    o.system = sys;
    o.backend = be;
    o.gamma_matched = gm;
    // A fixed number of flip-flop iterations: every backend must produce the same iterate
    // (the half-matched rope converges slowly: its free half is a cantilever).
    o.tolerance = 1e-15;
    o.max_iterations = 30;
    LatticeFitter fitter(c.m, o);
    Points s = c.m.RestNodes();
    lattice::Rotations R;
    const LatticeFitResult r = fitter.Fit(c.matched, c.targets, Points(3, 0), &s, &R);
    INFO(ToString(sys) << " " << ToString(be) << " gamma " << gm << " iterations " << r.iterations << " change " << r.last_change);
    CHECK(r.status != FitStatus::kSolveFailed);
    CHECK(r.iterations == 30);
    CHECK(s.allFinite());
    return s;
  };
  const Points ref_sym = run(TrackingSystem::kSymmetric, SparseBackend::kEigenLdlt, 0.1);
  CHECK((run(TrackingSystem::kSymmetric, SparseBackend::kCholmod, 0.1) - ref_sym).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((run(TrackingSystem::kSymmetric, SparseBackend::kEigenLu, 0.1) - ref_sym).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((run(TrackingSystem::kSymmetric, SparseBackend::kKlu, 0.1) - ref_sym).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((run(TrackingSystem::kSymmetric, SparseBackend::kUmfpack, 0.1) - ref_sym).cwiseAbs().maxCoeff() < 1e-9);
  const Points ref_paper = run(TrackingSystem::kPaper, SparseBackend::kEigenLu, 0.1);
  CHECK((run(TrackingSystem::kPaper, SparseBackend::kKlu, 0.1) - ref_paper).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((run(TrackingSystem::kPaper, SparseBackend::kUmfpack, 0.1) - ref_paper).cwiseAbs().maxCoeff() < 1e-9);
  // Γ = I: the two systems are the same equations.
  CHECK((run(TrackingSystem::kPaper, SparseBackend::kEigenLu, 1.0) - run(TrackingSystem::kSymmetric, SparseBackend::kEigenLdlt, 1.0))
            .cwiseAbs()
            .maxCoeff() < 1e-9);
  // Negative control: with Γ = 0.1 on part of the lattice they are not.
  CHECK((ref_paper - ref_sym).cwiseAbs().maxCoeff() > 1e-5);
}

TEST_CASE("Lattice fit: known nodes are held exactly; the symmetric fit lowers its energy", "[tracking][fit]") {
  FitCase c = MakeFitCase(sb::testing::Sheet());
  LatticeFitOptions o;
  o.tolerance = 1e-9;
  o.max_iterations = 100;
  LatticeFitter fitter(c.m, o);
  const std::vector<int> known = {0, 1, 2, 5};
  fitter.SetKnownNodes(known);
  Points kp(3, known.size());
  for (size_t k = 0; k < known.size(); ++k) kp.col(k) = c.m.RestNodes().col(known[k]) + Vec3(0, 0, 0.01);
  Points s = c.m.RestNodes();
  lattice::Rotations R;
  const LatticeFitResult r = fitter.Fit(c.matched, c.targets, kp, &s, &R);
  CHECK(r.status == FitStatus::kConverged);
  for (size_t k = 0; k < known.size(); ++k) CHECK((s.col(known[k]) - kp.col(k)).norm() < 1e-15);
  // The fit pulls the object towards the targets.
  const double before = sb::testing::Rms(c.m.Embed(c.m.RestNodes()), c.targets);
  const double after = sb::testing::Rms(c.m.Embed(s), c.targets);
  CHECK(after < 0.5 * before);
  // Wrong count of known positions: a clear error.
  CHECK_THROWS_AS(fitter.Fit(c.matched, c.targets, Points(3, 1), &s, &R), std::invalid_argument);
  CHECK_THROWS_AS(fitter.SetKnownNodes({0, 0}), std::invalid_argument);
  CHECK_THROWS_AS(fitter.SetKnownNodes({-1}), std::invalid_argument);
}

TEST_CASE("Lattice fit: no data and no known nodes is a solve failure, not NaN", "[tracking][fit]") {
  FitCase c = MakeFitCase(sb::testing::Volume());
  for (TrackingSystem sys : {TrackingSystem::kPaper, TrackingSystem::kSymmetric}) {
    LatticeFitOptions o;
    o.system = sys;
    LatticeFitter fitter(c.m, o);
    Points s = c.m.RestNodes();
    lattice::Rotations R;
    const LatticeFitResult r = fitter.Fit({}, Points(3, 0), Points(3, 0), &s, &R);
    CHECK(r.status == FitStatus::kSolveFailed);
    CHECK(s.allFinite());
  }
}

TEST_CASE("Lattice fit options are validated with field names", "[tracking][fit]") {
  const lattice::LatticeModel m = lattice::LatticeModel::Build(sb::testing::Volume().p_u, {});
  LatticeFitOptions o;
  o.system = TrackingSystem::kPaper;
  o.backend = SparseBackend::kEigenLdlt;
  CHECK_THROWS_WITH(LatticeFitter(m, o), Catch::Contains("fit.backend = eigen_ldlt"));
  o = {};
  o.gamma_matched = 0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("fit.gamma_matched = 0"));
  o = {};
  o.tolerance = -1;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("fit.tolerance = -1"));
  CHECK(ParseSparseBackend("klu") == SparseBackend::kKlu);
  CHECK_THROWS_WITH(ParseSparseBackend("mumps"), Catch::Contains("fit.backend = mumps"));
  CHECK(ParseTrackingSystem("paper") == TrackingSystem::kPaper);
}

TEST_CASE("Lattice fit: warm-started rotations reach the cold (SVD) fixed point", "[tracking][fit]") {
  for (const ObjectFixture& f : sb::testing::AllObjects()) {
    DYNAMIC_SECTION(f.name) {
      const FitCase c = MakeFitCase(f);
      auto run = [&](bool fast, bool warm, const lattice::Rotations& R0, Points* s, lattice::Rotations* R) {
        LatticeFitOptions o;
        o.fast_rotations = fast;
        o.warm_rotations = warm;
        o.tolerance = 1e-13;
        o.max_iterations = 2000;
        LatticeFitter fitter(c.m, o);
        *s = c.m.RestNodes();
        *R = R0;
        return fitter.Fit(c.matched, c.targets, Points(3, 0), s, R);
      };
      Points s_svd, s_warm, s_far;
      lattice::Rotations R_svd, R_warm, R_far;
      const LatticeFitResult r_svd = run(false, false, {}, &s_svd, &R_svd);
      const LatticeFitResult r_warm = run(true, true, {}, &s_warm, &R_warm);
      // A start ~172° away from the answer: Newton's Hessian is indefinite there, so the
      // fallback (cold polar) must take over, and the result must still be the same.
      const Mat3 far = Eigen::AngleAxisd(3.0, Vec3(0.2, 1, 0.3).normalized()).toRotationMatrix();
      const LatticeFitResult r_far = run(true, true, lattice::Rotations(c.m.NumNodes(), far), &s_far, &R_far);
      INFO("iterations svd " << r_svd.iterations << " warm " << r_warm.iterations << " far " << r_far.iterations);
      CHECK(r_svd.status == FitStatus::kConverged);
      CHECK(r_warm.status == FitStatus::kConverged);
      CHECK(r_far.status == FitStatus::kConverged);
      CHECK((s_warm - s_svd).cwiseAbs().maxCoeff() < 1e-9);
      CHECK((s_far - s_svd).cwiseAbs().maxCoeff() < 1e-9);
      double dR = 0.0, orth = 0.0;
      for (int i = 0; i < c.m.NumNodes(); ++i) {
        dR = std::max({dR, (R_warm[i] - R_svd[i]).cwiseAbs().maxCoeff(), (R_far[i] - R_svd[i]).cwiseAbs().maxCoeff()});
        orth = std::max(orth, (R_warm[i].transpose() * R_warm[i] - Mat3::Identity()).cwiseAbs().maxCoeff());
      }
      CHECK(dR < 1e-8);
      CHECK(orth < 1e-12);
      CHECK(r_warm.energy == Approx(r_svd.energy).epsilon(1e-9));
      // Negative control: the deformation is not rigid, so the rotations really vary.
      double spread = 0.0;
      for (const Mat3& Ri : R_svd) spread = std::max(spread, (Ri - R_svd[0]).cwiseAbs().maxCoeff());
      CHECK(spread > 0.05);
    }
  }
}

TEST_CASE("Lattice fit: the relative-energy stop ends early near the fixed point", "[tracking][fit]") {
  const FitCase c = MakeFitCase(sb::testing::Sheet());
  auto run = [&](double energy_tol, int max_it, Points* s) {
    LatticeFitOptions o;
    o.tolerance = 1e-13;
    o.energy_tolerance = energy_tol;
    o.max_iterations = max_it;
    LatticeFitter fitter(c.m, o);
    *s = c.m.RestNodes();
    lattice::Rotations R;
    return fitter.Fit(c.matched, c.targets, Points(3, 0), s, &R);
  };
  Points s_ref, s_e, s_off;
  const LatticeFitResult ref = run(0.0, 3000, &s_ref);
  const LatticeFitResult e = run(1e-4, 3000, &s_e);
  const LatticeFitResult off = run(0.0, 50, &s_off);
  INFO("iterations ref " << ref.iterations << " energy-stop " << e.iterations);
  CHECK(ref.status == FitStatus::kConverged);
  CHECK_FALSE(ref.energy_stop);
  CHECK(e.status == FitStatus::kConverged);
  CHECK(e.energy_stop);
  CHECK(e.iterations < ref.iterations);
  // The symmetric flip-flop is a descent method: the early stop's energy is above the fixed
  // point's, by little.
  CHECK(e.energy >= ref.energy * (1 - 1e-12));
  CHECK(e.energy < ref.energy * 1.01);
  CHECK((s_e - s_ref).colwise().norm().maxCoeff() < 1e-3);
  // Negative control: with the energy test off and a cap, the same fit is not converged.
  CHECK(off.status == FitStatus::kNotConverged);
  CHECK_FALSE(off.energy_stop);
  LatticeFitOptions bad;
  bad.energy_tolerance = -1;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("fit.energy_tolerance = -1"));
}

TEST_CASE("Lattice fit: Anderson acceleration reaches the plain fixed point in fewer iterations", "[tracking][fit]") {
  for (const ObjectFixture& f : sb::testing::AllObjects()) {
    DYNAMIC_SECTION(f.name) {
      const FitCase c = MakeFitCase(f);
      auto run = [&](int depth, TrackingSystem sys, Points* s) {
        LatticeFitOptions o;
        o.system = sys;
        o.anderson_depth = depth;
        o.tolerance = 1e-10;
        o.max_iterations = 3000;
        return FitFromRest(c, o, s);
      };
      Points s_plain, s_aa, s_paper0, s_paper5;
      const LatticeFitResult plain = run(0, TrackingSystem::kSymmetric, &s_plain);
      const LatticeFitResult aa = run(5, TrackingSystem::kSymmetric, &s_aa);
      INFO("iterations plain " << plain.iterations << " anderson " << aa.iterations);
      REQUIRE(plain.status == FitStatus::kConverged);
      REQUIRE(aa.status == FitStatus::kConverged);
      // Negative control: the plain flip-flop needs more than the default cap (10) here.
      CHECK(plain.iterations > 10);
      CHECK(aa.iterations < plain.iterations);
      CHECK((s_aa - s_plain).cwiseAbs().maxCoeff() < 1e-7);
      CHECK(aa.energy == Approx(plain.energy).epsilon(1e-8));
      // The paper system has no energy to guard the extrapolation: the option is ignored.
      run(0, TrackingSystem::kPaper, &s_paper0);
      run(5, TrackingSystem::kPaper, &s_paper5);
      CHECK((s_paper0 - s_paper5).cwiseAbs().maxCoeff() == 0.0);
    }
  }
  LatticeFitOptions bad;
  bad.anderson_depth = 21;
  CHECK_THROWS_WITH(bad.Validate(), Catch::Contains("fit.anderson_depth = 21"));
}

TEST_CASE("Lattice fit: converged means within tolerance of the fixed point, not a small last step", "[tracking][fit]") {
  for (const ObjectFixture& f : sb::testing::AllObjects()) {
    DYNAMIC_SECTION(f.name) {
      const FitCase c = MakeFitCase(f);
      auto run = [&](double tol, int cap, Points* s) {
        LatticeFitOptions o;
        o.tolerance = tol;
        o.max_iterations = cap;
        return FitFromRest(c, o, s);
      };
      Points s_ref, s_tol, s_cap;
      REQUIRE(run(1e-13, 5000, &s_ref).status == FitStatus::kConverged);
      for (double tol : {1e-3, 1e-4, 1e-5}) {
        const LatticeFitResult r = run(tol, 5000, &s_tol);
        const double dist = (s_tol - s_ref).colwise().norm().maxCoeff();
        INFO("tolerance " << tol << ": " << r.iterations << " iterations, last step " << r.last_change << " m, estimate "
                          << r.remaining << " m, true distance " << dist << " m");
        CHECK(r.status == FitStatus::kConverged);
        CHECK(r.remaining < tol);
        // An estimate: the step ratio still grows in the early iterations, so it can be low;
        // measured within 1.8× (rope at 1e-3, 9 iterations) and 1.05× at 1e-4.
        CHECK(dist < 2 * tol);
        // On the rope and sheet the flip-flop contracts slowly, so the last step alone
        // underestimates the distance: a bare step test would have stopped earlier, farther
        // away. (The volume contracts fast, ρ < 1/2: there the step itself bounds it.)
        if (f.name != "volume") CHECK(r.last_change < dist);
      }
      // Negative control: stopped by the cap, not converged, and really farther off.
      const LatticeFitResult capped = run(1e-5, 2, &s_cap);
      CHECK(capped.status == FitStatus::kNotConverged);
      CHECK(capped.remaining >= 1e-5);
      CHECK((s_cap - s_ref).colwise().norm().maxCoeff() > 1e-5);
    }
  }
}
