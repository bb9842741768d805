// Tests of the ARAP core (controller/lattice/src/arap.cpp): gradient, optimal rotations,
// solver convergence, fixed points, bad input.
#include <catch2/catch.hpp>

#include "servo_fixtures.h"

using namespace sb;
using namespace sb::lattice;
using namespace sb::servo::testing;

namespace {

Points Perturbed(const LatticeModel& m, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  Points s = m.RestNodes();
  for (int k = 0; k < s.size(); ++k) s.data()[k] += n(rng);
  return s;
}

double TrueEnergy(const LatticeModel& m, const Points& s) {
  Rotations R;
  ComputeRotations(m, s, &R);
  return ArapEnergy(m, s, R);
}

}  // namespace

TEST_CASE("ArapEnergy gradient equals 2(Ls - b) (central differences)", "[arap]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const LatticeModel m = MakeLattice(sh);
    const Points s = Perturbed(m, 0.004, 3);
    Rotations R;
    ComputeRotations(m, s, &R);
    Points b;
    ArapRhs(m, R, &b);
    const Eigen::MatrixXd grad = 2.0 * ((m.Laplacian() * s.transpose()).transpose() - b);
    // Negative control: the same formula with the rest rotations (identity) is not the gradient.
    Points b_wrong;
    ArapRhs(m, Rotations(m.NumNodes(), Mat3::Identity()), &b_wrong);
    const Eigen::MatrixXd grad_wrong = 2.0 * ((m.Laplacian() * s.transpose()).transpose() - b_wrong);
    // Step 1e-6 m: truncation O(h²·E''') ~ 1e-12 against gradients ~1e-3; rounding ~ eps·E/h ~ 1e-13.
    const double h = 1e-6;
    double err = 0.0, err_wrong = 0.0, scale = 0.0;
    for (int k = 0; k < s.size(); k += 7) {
      Points sp = s, sm = s;
      sp.data()[k] += h;
      sm.data()[k] -= h;
      const double fd = (TrueEnergy(m, sp) - TrueEnergy(m, sm)) / (2 * h);
      err = std::max(err, std::abs(fd - grad.data()[k]));
      err_wrong = std::max(err_wrong, std::abs(fd - grad_wrong.data()[k]));
      scale = std::max(scale, std::abs(fd));
    }
    INFO(Name(sh) << ": max |fd - 2(Ls-b)| = " << err << ", scale " << scale);
    CHECK(err < 1e-6 * scale);
    CHECK(err_wrong > 1e-2 * scale);
  }
}

TEST_CASE("ComputeRotations returns proper rotations that minimise each one-ring energy", "[arap]") {
  const LatticeModel m = MakeLattice(Shape::kVolume);
  const Points s = Perturbed(m, 0.01, 5);
  Rotations R;
  ComputeRotations(m, s, &R);
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  auto local = [&](int i, const Mat3& Ri) {
    double e = 0.0;
    for (int k = off[i]; k < off[i + 1]; ++k) {
      const int j = idx[k];
      e += w[k] * ((s.col(i) - s.col(j)) - Ri * (m.RestNodes().col(i) - m.RestNodes().col(j))).squaredNorm();
    }
    return e;
  };
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  int worse = 0, total = 0;
  for (int i = 0; i < m.NumNodes(); ++i) {
    CHECK((R[i].transpose() * R[i] - Mat3::Identity()).norm() < 1e-12);
    CHECK(R[i].determinant() == Approx(1.0).margin(1e-12));
    for (int t = 0; t < 4; ++t) {
      const Vec3 d(n(rng), n(rng), n(rng));
      const Mat3 Rp = Eigen::AngleAxisd(1e-3, d.normalized()).toRotationMatrix() * R[i];  // on the manifold
      ++total;
      worse += local(i, Rp) > local(i, R[i]);
    }
  }
  CHECK(worse == total);
  // A mirrored lattice: the SVD gives a reflection, which must be fixed to det = +1.
  Points mirrored = m.RestNodes();
  mirrored.row(0) *= -1.0;
  ComputeRotations(m, mirrored, &R);
  for (const Mat3& Ri : R) CHECK(Ri.determinant() == Approx(1.0).margin(1e-12));
}

TEST_CASE("ArapSolver: rest shape is a fixed point, rigid motions are recovered rigidly", "[arap]") {
  for (Shape sh : {Shape::kRope, Shape::kSheet, Shape::kVolume}) {
    const LatticeModel m = MakeLattice(sh);
    const Scene sc = MakeGrippers(m);
    std::vector<int> fixed = sc.gripped[0];
    fixed.insert(fixed.end(), sc.gripped[1].begin(), sc.gripped[1].end());
    ArapSolver solver(m, fixed);
    Points pos(3, fixed.size());
    for (size_t k = 0; k < fixed.size(); ++k) pos.col(k) = m.RestNodes().col(fixed[k]);
    Points s = m.RestNodes();
    auto r = solver.Solve(pos, &s);
    CHECK(r.status == ArapStatus::kConverged);
    CHECK(r.iterations == 1);
    CHECK((s - m.RestNodes()).cwiseAbs().maxCoeff() < 1e-12);

    Isometry3 X = Isometry3::Identity();
    X.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    X.translation() = Vec3(0.3, -0.2, 0.5);
    for (size_t k = 0; k < fixed.size(); ++k) pos.col(k) = X * Vec3(m.RestNodes().col(fixed[k]));
    s = m.RestNodes();
    ArapSolveOptions o;
    o.max_iterations = 5000;
    r = solver.Solve(pos, &s, nullptr, o);
    INFO(Name(sh) << " iterations " << r.iterations);
    CHECK(r.status == ArapStatus::kConverged);
    const Points expect = X * m.RestNodes();
    CHECK((s - expect).cwiseAbs().maxCoeff() < 1e-8);
  }
}

TEST_CASE("ArapSolver converges with a monotonically decreasing energy", "[arap]") {
  const LatticeModel m = MakeLattice(Shape::kSheet);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kTwisted);
  CHECK(eq.solve.status == ArapStatus::kConverged);
  CHECK(eq.solve.last_change < 1e-13);
  // Flip-flop is block-coordinate descent: E must not increase from one iteration to the next.
  std::vector<int> fixed = sc.gripped[0];
  fixed.insert(fixed.end(), sc.gripped[1].begin(), sc.gripped[1].end());
  ArapSolver solver(m, fixed);
  Points pos(3, fixed.size());
  for (size_t k = 0; k < fixed.size(); ++k) pos.col(k) = eq.s.col(fixed[k]);
  Points s = m.RestNodes();
  ArapSolveOptions one;
  one.max_iterations = 1;
  double prev = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 30; ++it) {
    solver.Solve(pos, &s, nullptr, one);
    const double E = TrueEnergy(m, s);
    CHECK(E <= prev * (1 + 1e-12));
    prev = E;
  }
  // And the equilibrium has zero gradient on the free nodes.
  Points b;
  ArapRhs(m, eq.R, &b);
  const Eigen::MatrixXd g = (m.Laplacian() * eq.s.transpose()).transpose() - b;
  double gmax = 0.0;
  for (int n : solver.FreeNodes()) gmax = std::max(gmax, g.col(n).norm());
  CHECK(gmax < 1e-10);
}

TEST_CASE("ArapSolver bad input: clear errors or statuses, never NaN out", "[arap]") {
  const LatticeModel m = MakeLattice(Shape::kVolume);
  CHECK_THROWS_WITH(ArapSolver(m, {0, 0}), Catch::Contains("duplicate"));
  CHECK_THROWS_WITH(ArapSolver(m, {-1}), Catch::Contains("arap.fixed_nodes[0]"));
  CHECK_THROWS_WITH(ArapSolver(m, {m.NumNodes()}), Catch::Contains("out of range") || Catch::Contains("node index"));
  // No fixed node: L_ff singular -> status.
  ArapSolver none(m, {});
  Points s = m.RestNodes();
  CHECK(none.Solve(Points(3, 0), &s).status == ArapStatus::kFactorizationFailed);
  ArapSolver one(m, {0});
  Points bad(3, 1);
  bad << std::nan(""), 0, 0;
  s = m.RestNodes();
  CHECK(one.Solve(bad, &s).status == ArapStatus::kNonFinite);
  CHECK(s.allFinite());
  CHECK_THROWS_WITH(one.Solve(Points(3, 2), &s), Catch::Contains("arap.fixed_positions.cols"));
  ArapSolveOptions o;
  o.tolerance = -1;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("arap.tolerance = -1"));
}
