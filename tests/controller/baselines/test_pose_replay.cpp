// pose-replay: drives rigid grippers back to the desired-phase poses and stops there;
// saturation, action mask, regrasp target and call-order errors.
#include <catch2/catch.hpp>

#include "baseline_fixtures.h"
#include "softbench/baselines/pose_replay.h"

using namespace sb;
using namespace sb::ctrl;
using namespace sb::ctrl::testing;

namespace {

std::vector<Isometry3> Desired() {
  auto X = SheetGrippers();
  X[0] = Moved(X[0], Vec3(0.03, 0.02, 0.05), Vec3(1, 0, 0), 0.3);
  X[1] = Moved(X[1], Vec3(-0.04, 0.0, 0.02), Vec3(0, 1, 1), -0.4);
  return X;
}

std::vector<Isometry3> Initial() {
  auto X = SheetGrippers();
  X[0] = Moved(X[0], Vec3(0.0, -0.03, 0.0), Vec3(0, 0, 1), 0.5);
  return X;
}

double MaxPosError(const std::vector<Isometry3>& a, const std::vector<Isometry3>& b) {
  double e = 0;
  for (size_t g = 0; g < a.size(); ++g) e = std::max(e, PoseDelta(a[g], b[g]).head<3>().norm());
  return e;
}
double MaxRotError(const std::vector<Isometry3>& a, const std::vector<Isometry3>& b) {
  double e = 0;
  for (size_t g = 0; g < a.size(); ++g) e = std::max(e, PoseDelta(a[g], b[g]).tail<3>().norm());
  return e;
}

}  // namespace

TEST_CASE("pose-replay: rigid grippers return to the recorded poses and it stops within tolerance",
          "[baselines][pose_replay]") {
  const PoseReplayOptions o;
  PoseReplayController c(o);
  const EpisodeInfo info = SheetInfo();
  const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 3000);
  REQUIRE(run.done);
  CHECK(run.reason.find("desired-shape pose") != std::string::npos);
  CHECK(MaxPosError(run.X_final, Desired()) <= o.pos_tol);
  CHECK(MaxRotError(run.X_final, Desired()) <= o.rot_tol);
  // Saturation: the caps hold and bind (the 6 cm error at gain 1 asks for 6 cm/s).
  CHECK(run.max_v <= o.max_linear_speed + 1e-12);
  CHECK(run.max_w <= o.max_angular_speed + 1e-12);
  CHECK(run.max_v > 0.99 * o.max_linear_speed);
  CHECK(run.finite);
  CHECK(run.counts_ok);
  CHECK(run.names_ok);
  // Exponential approach: well within 30 s at k = 1/s.
  CHECK(run.frames < 30 * 30);
  // Not a shape error: no estimate.
  for (double e : run.estimates) CHECK(std::isnan(e));
}

TEST_CASE("pose-replay: negative controls — too few frames or a tiny gain do not reach the target",
          "[baselines][pose_replay]") {
  const EpisodeInfo info = SheetInfo();
  {
    PoseReplayController c;
    const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 20);
    CHECK_FALSE(run.done);
    CHECK(MaxPosError(run.X_final, Desired()) > 0.01);
  }
  {
    PoseReplayOptions o;
    o.gain = 1e-3;
    PoseReplayController c(o);
    const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 600);
    CHECK_FALSE(run.done);
    CHECK(MaxPosError(run.X_final, Desired()) > o.pos_tol);
  }
}

TEST_CASE("pose-replay: forbidden components are exactly zero and do not block done", "[baselines][pose_replay]") {
  // Planar mask: vx, vy, wz. The desired poses also differ in z and in roll, which the
  // controller may not correct.
  const std::vector<bool> planar = {true, true, false, false, false, true};
  const EpisodeInfo info = SheetInfo(planar);
  PoseReplayController c;
  const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 3000);
  REQUIRE(run.done);
  CHECK(run.max_forbidden == 0.0);
  // z never moved from the initial poses; x, y reached.
  const auto X0 = Initial(), Xs = Desired();
  for (size_t g = 0; g < X0.size(); ++g) {
    CHECK(run.X_final[g].translation().z() == Approx(X0[g].translation().z()).margin(1e-12));
    CHECK((run.X_final[g].translation() - Xs[g].translation()).head<2>().norm() <= 1e-4);
  }
}

TEST_CASE("pose-replay: after a regrasp the target stays the desired-phase pose", "[baselines][pose_replay]") {
  PoseReplayController c;
  const EpisodeInfo info = SheetInfo();
  const ServoRun run = RunEpisode(c, info, Desired(), Initial(), 3000, /*regrasp=*/true);
  REQUIRE(c.Targets().size() == 2);
  CHECK(MaxPosError(c.Targets(), Desired()) < 1e-12);
  CHECK(run.done);
  CHECK(MaxPosError(run.X_final, Desired()) <= 1e-4);
}

TEST_CASE("pose-replay: call-order errors and the first frame's zero ramp", "[baselines][pose_replay]") {
  PoseReplayController c;
  const EpisodeInfo info = SheetInfo();
  c.Begin(info);
  c.OnGrasp(SheetGrasp(info));
  CHECK_THROWS_AS(c.Act(0.0), std::logic_error);
  Observation o;
  o.X_WG = Initial();
  c.Observe(o);
  c.OnDesiredShape();
  o.X_WG = Desired();
  c.Observe(o);
  c.OnServoStart();
  const Action a0 = c.Act(0.0);
  REQUIRE(a0.twists.size() == 2);
  CHECK(a0.twists[0].v.norm() == 0.0);  // ramp: k(0) = 0
  CHECK_FALSE(a0.done);
  const Action a1 = c.Act(1.0);
  CHECK(a1.twists[0].v.norm() > 0.0);
  // Moving towards the recorded (Initial) pose.
  CHECK(a1.twists[0].v.dot(Initial()[0].translation() - Desired()[0].translation()) > 0.0);
}
