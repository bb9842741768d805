// adaptive: closed loop on a synthetic linear object (feature motion = A · gripper motion),
// with a wrong initial Jacobian that only Broyden (or exploration) can fix; the contract;
// the ARAP feature source on a rigidly moved cloud.
#include <catch2/catch.hpp>

#include "baseline_fixtures.h"
#include "softbench/baselines/adaptive.h"
#include "softbench/baselines/feature_jacobian.h"

using namespace sb;
using namespace sb::ctrl;
using namespace sb::ctrl::testing;

namespace {

/// The object's true Jacobian over all rest points: the diminishing-rigidity structure with
/// each translation block turned by `theta` about z (so the controller's rigidity guess is
/// `theta` off in the horizontal plane), rotation blocks as the model.
Eigen::MatrixXd TrueMap(const EpisodeInfo& info, double theta) {
  const Grasp g = SheetGrasp(info);
  std::vector<Points> held;
  std::vector<Vec3> origins;
  for (size_t k = 0; k < g.X_WG.size(); ++k) {
    Points h(3, static_cast<Eigen::Index>(g.held[k].size()));
    for (size_t j = 0; j < g.held[k].size(); ++j) h.col(j) = info.rest_cloud.col(g.held[k][j]);
    held.push_back(h);
    origins.push_back(g.X_WG[k].translation());
  }
  Eigen::MatrixXd A = DiminishingRigidityJacobian(info.rest_cloud, info.rest_cloud, held, origins, 20.0);
  const Mat3 R = Eigen::AngleAxisd(theta, Vec3::UnitZ()).toRotationMatrix();
  for (Eigen::Index i = 0; i < A.rows(); i += 3)
    for (Eigen::Index c = 0; c < A.cols(); c += 6) A.block<3, 3>(i, c) = A.block<3, 3>(i, c) * R;
  return A;
}

std::vector<Isometry3> Desired(double angle = 0) {
  auto X = SheetGrippers();
  X[0] = Moved(X[0], Vec3(0.03, 0.02, 0.05), Vec3(1, 0, 0), angle);
  X[1] = Moved(X[1], Vec3(-0.04, 0.0, 0.02), Vec3(0, 1, 1), -angle);
  return X;
}

std::vector<Isometry3> Initial() {
  auto X = SheetGrippers();
  X[0] = Moved(X[0], Vec3(0.0, -0.03, 0.0));
  X[1] = Moved(X[1], Vec3(0.02, 0.02, -0.01));
  return X;
}

/// The true (noise-free) RMSE over the controller's features between two gripper states.
double TrueFeatureRmse(const Eigen::MatrixXd& A, const std::vector<int>& features, const std::vector<Isometry3>& X,
                       const std::vector<Isometry3>& X_star) {
  const Eigen::VectorXd d = A * StackedDelta(X_star, X);  // linear: p(X) − p(X*) to first order
  double s = 0;
  for (int i : features) s += d.segment<3>(3 * i).squaredNorm();
  return std::sqrt(s / static_cast<double>(features.size()));
}

struct Result {
  ServoRun run;
  double rmse = 0;
};

Result Run(const AdaptiveOptions& o, double theta, const std::vector<bool>& allowed, double threshold,
           double noise = 0.0, double angle = 0.0, int frames = 900) {
  EpisodeInfo info = SheetInfo(allowed);
  info.threshold = threshold;
  const Eigen::MatrixXd A = TrueMap(info, theta);
  AdaptiveController c(o, std::make_unique<LinearObject>(A, noise));
  Result r;
  r.run = RunEpisode(c, info, Desired(angle), Initial(), frames);
  r.rmse = TrueFeatureRmse(A, c.FeatureIndices(), r.run.X_final, Desired(angle));
  return r;
}

const std::vector<bool> kTranslation = {true, true, true, false, false, false};

}  // namespace

TEST_CASE("adaptive: converges on a linear object whose Jacobian the rigidity guess has 120 deg off",
          "[baselines][adaptive]") {
  const AdaptiveOptions o;
  const Result r = Run(o, 2.0 * M_PI / 3.0, kTranslation, 0.001);
  CAPTURE(r.run.reason, r.run.frames);
  CHECK(r.run.done);
  CHECK(r.run.reason.find("below the threshold") != std::string::npos);
  CHECK(r.rmse < 0.001);
  CHECK(r.run.max_forbidden == 0.0);
  CHECK(r.run.max_v <= o.max_linear_speed + 1e-12);
  CHECK(r.run.finite);
}

TEST_CASE("adaptive: negative control — without Broyden the wrong guess does not converge", "[baselines][adaptive]") {
  AdaptiveOptions o;
  o.broyden_rate = 0.0;
  const Result r = Run(o, 2.0 * M_PI / 3.0, kTranslation, 0.001);
  CAPTURE(r.run.reason, r.run.frames);
  CHECK(r.rmse > 0.005);
  CHECK(r.run.reason.find("below the threshold") == std::string::npos);
  // ... while a guess only 30 deg off converges without learning (the test can pass).
  const Result ok = Run(o, M_PI / 6.0, kTranslation, 0.001);
  CHECK(ok.run.done);
  CHECK(ok.rmse < 0.001);
}

TEST_CASE("adaptive: exploration measures the Jacobian, then servoes without learning", "[baselines][adaptive]") {
  AdaptiveOptions o;
  o.init = "explore";
  o.broyden_rate = 0.0;
  EpisodeInfo info = SheetInfo(kTranslation);
  info.threshold = 0.001;
  const Eigen::MatrixXd A = TrueMap(info, 2.0 * M_PI / 3.0);
  AdaptiveController c(o, std::make_unique<LinearObject>(A));
  const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 1200);
  CAPTURE(run.reason, run.frames);
  CHECK(run.done);
  CHECK(TrueFeatureRmse(A, c.FeatureIndices(), run.X_final, Desired()) < 0.001);
  CHECK(c.BroydenUpdates() == 2 * 6);  // out and back per translation component
  // The translation columns are the object's (exactly linear there); rotation ones untouched.
  const auto& f = c.FeatureIndices();
  Eigen::MatrixXd Af(3 * f.size(), A.cols());
  for (size_t k = 0; k < f.size(); ++k) Af.middleRows(3 * k, 3) = A.middleRows(3 * f[k], 3);
  const Eigen::MatrixXd& J = c.Jacobian();
  for (int col : {0, 1, 2, 6, 7, 8}) CHECK((J.col(col) - Af.col(col)).norm() < 1e-6 * Af.col(col).norm());
  CHECK(run.max_forbidden == 0.0);
}

TEST_CASE("adaptive: full 6-DOF with rotations and feature noise", "[baselines][adaptive]") {
  const AdaptiveOptions o;
  const Result r = Run(o, M_PI / 2.0, std::vector<bool>(6, true), 0.003, 3e-4, 0.2);
  CAPTURE(r.run.reason, r.run.frames);
  CHECK(r.run.done);
  CHECK(r.run.reason.find("below the threshold") != std::string::npos);
  CHECK(r.rmse < 0.003);
  CHECK(r.run.max_w <= o.max_angular_speed + 1e-12);
}

TEST_CASE("adaptive: contract — twist count, finite outputs, estimates, regrasp", "[baselines][adaptive][contract]") {
  EpisodeInfo info = SheetInfo();
  const Eigen::MatrixXd A = TrueMap(info, 0.3);
  AdaptiveOptions o;
  o.features = 10;
  AdaptiveController c(o, std::make_unique<LinearObject>(A, 1e-4));
  c.Begin(info);
  c.OnGrasp(SheetGrasp(info));
  Observation frame;
  const PointCloud cloud{info.rest_cloud};
  frame.cloud = &cloud;
  frame.X_WG = SheetGrippers();
  CHECK(std::isnan(c.Observe(frame).estimate));  // before OnDesiredShape
  CHECK_THROWS_AS(c.OnServoStart(), std::logic_error);
  CHECK_THROWS_AS(c.Act(0.0), std::logic_error);

  const ServoRun run = RunEpisode(c, info, Desired(0.1), Initial(), 200, /*regrasp=*/true);
  CHECK(run.counts_ok);
  CHECK(run.finite);
  CHECK(run.names_ok);
  REQUIRE_FALSE(run.estimates.empty());
  for (double e : run.estimates) CHECK(std::isfinite(e));
  REQUIRE(c.ObjectEstimate() != nullptr);
  CHECK(c.ObjectEstimate()->cols() == info.rest_cloud.cols());
  CHECK(c.FeatureIndices().size() == 10);
  const Drawing d = c.Draw();
  CHECK(d.nodes.cols() == 10);
  CHECK(d.edges.cols() == 0);
  CHECK(c.Jacobian().rows() == 30);
  CHECK(c.Jacobian().cols() == 12);
  CHECK(c.Jacobian().allFinite());
}

TEST_CASE("adaptive: the ARAP feature source follows a rigidly moved cloud", "[baselines][adaptive][tracking]") {
  const EpisodeInfo info = SheetInfo();
  auto tracker = MakeArapPointTracker();
  tracker->Begin(info);
  Grasp grasp = SheetGrasp(info);
  tracker->OnGrasp(grasp);
  Observation frame;
  PointCloud cloud{info.rest_cloud};
  frame.cloud = &cloud;
  frame.X_WG = grasp.X_WG;
  std::string reason;
  REQUIRE(tracker->Update(frame, &reason));
  auto rms = [](const Points& a, const Points& b) { return std::sqrt((a - b).colwise().squaredNorm().mean()); };
  CHECK(rms(tracker->Estimate(), info.rest_cloud) < 1e-3);
  const Vec3 step(0.002, 0.0, 0.001);
  for (int f = 1; f <= 5; ++f) {
    cloud.p_W = info.rest_cloud.colwise() + f * step;
    for (auto& X : frame.X_WG) X.translation() += step;
    REQUIRE(tracker->Update(frame, &reason));
  }
  CHECK(rms(tracker->Estimate(), cloud.p_W) < 2e-3);
  // An empty cloud is a lost frame with a reason, the estimate kept.
  const Points before = tracker->Estimate();
  PointCloud empty;
  frame.cloud = &empty;
  CHECK_FALSE(tracker->Update(frame, &reason));
  CHECK_FALSE(reason.empty());
  CHECK(tracker->Estimate() == before);
  CHECK(tracker->Draw().nodes.cols() == 8 * 8 * 3);
  CHECK(tracker->Draw().edges.cols() > 0);
}
