// The adaptive baseline's pieces: Broyden's update, the diminishing-rigidity guess, the
// masked damped step and farthest-point feature sampling.
#include <catch2/catch.hpp>
#include <random>

#include "baseline_fixtures.h"
#include "softbench/baselines/feature_jacobian.h"
#include "softbench/baselines/feature_sampling.h"

using namespace sb;
using namespace sb::ctrl;

namespace {

// Relative error of J to A after n random (Δq, Δs = A Δq) pairs.
double BroydenError(double rate, int n, double noise = 0.0) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  const int rows = 30, cols = 12;
  Eigen::MatrixXd A(rows, cols);
  for (int k = 0; k < A.size(); ++k) A.data()[k] = N(rng);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, cols);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd dq(cols), e(rows);
    for (int k = 0; k < cols; ++k) dq(k) = 1e-3 * N(rng);
    for (int k = 0; k < rows; ++k) e(k) = noise * N(rng);
    BroydenUpdate(&J, A * dq + e, dq, rate, 1e-6);
  }
  return (J - A).norm() / A.norm();
}

}  // namespace

TEST_CASE("Broyden: random twists recover a constant linear map, rate 0 does not", "[baselines][broyden]") {
  const double e50 = BroydenError(0.5, 50), e500 = BroydenError(0.5, 500);
  CHECK(e50 < 0.5);
  CHECK(e500 < 1e-6);  // |E|² shrinks by ~(1 − 0.75/12) a step: ~1e-7 after 500
  CHECK(e500 < e50);
  CHECK(BroydenError(0.1, 3000) < 1e-6);
  // Negative control: no learning.
  CHECK(BroydenError(0.0, 500) == Approx(1.0));
  // Feature noise (1 µm on 1 mm steps) leaves a small bias, not a blow-up.
  CHECK(BroydenError(0.1, 3000, 1e-6) < 0.05);
}

TEST_CASE("Broyden: one rate-1 update maps Δq exactly, tiny steps are skipped", "[baselines][broyden]") {
  Eigen::MatrixXd J = Eigen::MatrixXd::Identity(6, 6);
  Eigen::VectorXd dq(6), ds(6);
  dq << 0.01, 0, 0, 0, 0.02, 0;
  ds << 1, 2, 3, 4, 5, 6;
  const Eigen::MatrixXd J0 = J;
  REQUIRE(BroydenUpdate(&J, ds, dq, 1.0, 1e-4));
  CHECK((J * dq - ds).norm() < 1e-9);
  // Directions orthogonal to Δq are untouched.
  Eigen::VectorXd orth = Eigen::VectorXd::Zero(6);
  orth(1) = 1;
  CHECK(((J - J0) * orth).norm() < 1e-12);
  const Eigen::MatrixXd J1 = J;
  CHECK_FALSE(BroydenUpdate(&J, ds, 1e-6 * dq, 1.0, 1e-4));
  CHECK(J == J1);
}

TEST_CASE("diminishing rigidity: held features follow the gripper rigidly, far ones less", "[baselines][rigidity]") {
  Points rest(3, 3);
  rest << 0.0, 0.1, 0.3,  //
      0.0, 0.0, 0.0,      //
      0.0, 0.0, 0.0;
  Points now = rest;
  now.col(2) += Vec3(0, 0.05, 0);
  const std::vector<Points> held = {rest.col(0)};
  const std::vector<Vec3> origin = {Vec3(0, 0, 0.01)};
  const double k = 20;
  const Eigen::MatrixXd J = DiminishingRigidityJacobian(now, rest, held, origin, k);
  REQUIRE(J.rows() == 9);
  REQUIRE(J.cols() == 6);
  CHECK((J.block<3, 3>(0, 0) - Mat3::Identity()).norm() < 1e-12);
  CHECK(J(3, 0) == Approx(std::exp(-k * 0.1)));
  CHECK(J(6, 0) == Approx(std::exp(-k * 0.3)));
  // Rotation columns: w (ω × (s − o)) for the current position s.
  const Vec3 w(0.1, -0.2, 0.3);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q.tail<3>() = w;
  const Eigen::VectorXd sdot = J * q;
  for (int i = 0; i < 3; ++i) {
    const Vec3 expect = J(3 * i, 0) * w.cross(Vec3(now.col(i)) - origin[0]);
    CHECK((sdot.segment<3>(3 * i) - expect).norm() < 1e-12);
  }
}

TEST_CASE("damped step: least squares over the allowed components only", "[baselines][damped_step]") {
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd J(24, 12);
  for (int k = 0; k < J.size(); ++k) J.data()[k] = N(rng);
  Eigen::VectorXd x(12);
  for (int k = 0; k < 12; ++k) x(k) = N(rng);
  const Eigen::VectorXd e = J * x;
  double smin = -1, smax = -1;
  const Eigen::VectorXd full = DampedStep(J, e, std::vector<bool>(6, true), 0.0, &smin, &smax);
  CHECK((full + x).norm() < 1e-9);
  CHECK(smin > 0);
  CHECK(smax >= smin);
  const std::vector<bool> planar = {true, true, false, false, false, true};
  const Eigen::VectorXd masked = DampedStep(J, e, planar, 1e-3);
  for (int c = 0; c < 12; ++c)
    if (!planar[c % 6]) CHECK(masked(c) == 0.0);
  // It is the least-squares step of the allowed columns: the residual is orthogonal to them.
  const Eigen::VectorXd r = e + J * masked;
  for (int c = 0; c < 12; ++c)
    if (planar[c % 6]) CHECK(std::abs(J.col(c).dot(r)) < 1e-2 * e.norm());
  // Non-finite input: zero step.
  Eigen::VectorXd bad = e;
  bad(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(DampedStep(J, bad, planar, 1e-3).norm() == 0.0);
}

TEST_CASE("farthest-point sampling: deterministic, distinct, spread over the region", "[baselines][features]") {
  const Points P = testing::SheetRest();
  std::vector<int> region;
  for (int i = 0; i < P.cols(); ++i)
    if (P(0, i) > 0.0) region.push_back(i);
  const auto a = FarthestPointSample(P, region, 24), b = FarthestPointSample(P, region, 24);
  REQUIRE(a.size() == 24);
  CHECK(a == b);
  double dmin = 1e9;
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(P(0, a[i]) > 0.0);
    for (size_t j = i + 1; j < a.size(); ++j) dmin = std::min(dmin, (P.col(a[i]) - P.col(a[j])).norm());
  }
  // 24 points over a 0.14 × 0.2 m half sheet: a ~3 cm grid; the first 24 region points
  // (one column of the grid) are 1 cm apart.
  CHECK(dmin > 0.025);
  CHECK(FarthestPointSample(P, {3, 5}, 24).size() == 2);
  CHECK_THROWS_AS(FarthestPointSample(P, {-1}, 3), std::invalid_argument);
  CHECK_THROWS_AS(FarthestPointSample(P, {}, 0), std::invalid_argument);
}
