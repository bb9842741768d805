// Control law (§V-B): pseudo-inverse, gains, ramp, masks, saturation, statuses; closed loop
// on the ARAP plant.
#include <catch2/catch.hpp>
#include <cstdio>

#include "arap_plant.h"
#include "softbench/servo/servo.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

ControlOptions Unbounded() {
  ControlOptions o;
  o.damping = 0.0;
  o.rcond = 1e-12;
  o.max_linear_speed = 0.0;
  o.max_angular_speed = 0.0;
  return o;
}

}  // namespace

TEST_CASE("ComputeCommand: exact pseudo-inverse, diagonal gain, ramp", "[control]") {
  std::srand(3);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(30, 12);
  Eigen::VectorXd x(12);
  x << 0.1, 0.2, -0.3, 0.05, -0.02, 0.01, -0.1, 0.0, 0.3, 0.02, 0.03, -0.04;
  const Eigen::VectorXd e = J * x;
  ControlOptions o = Unbounded();
  o.gain = 2.0;
  o.gain_rotation = 0.5;
  const ControlCommand c = ComputeCommand(J, e, 10.0, o);
  REQUIRE(c.twists.size() == 2);
  for (int l = 0; l < 2; ++l) {
    CHECK((c.twists[l].v + 2.0 * x.segment<3>(6 * l)).norm() < 1e-12);
    CHECK((c.twists[l].w + 0.5 * x.segment<3>(6 * l + 3)).norm() < 1e-12);
  }
  CHECK_FALSE(c.singular);
  o.ramp_time = 4.0;
  const ControlCommand c0 = ComputeCommand(J, e, 0.0, o), c1 = ComputeCommand(J, e, 1.0, o);
  CHECK(c0.twists[0].v.norm() == 0.0);
  CHECK((c1.twists[0].v - 0.25 * c.twists[0].v).norm() < 1e-12);
}

TEST_CASE("ComputeCommand: axis gains scale each twist component (the paper's diagonal gain)", "[control]") {
  std::srand(5);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(30, 12);
  const Eigen::VectorXd e = Eigen::VectorXd::Random(30);
  ControlOptions o = Unbounded();
  o.gain = 0.7;
  o.ramp_time = 4.0;  // the ramp multiplies K as a whole
  const ControlCommand plain = ComputeCommand(J, e, 1.0, o);
  // Negative control: all ones is the scalar gain, bit for bit.
  ControlOptions ones = o;
  ones.axis_gains = {1, 1, 1, 1, 1, 1};
  const ControlCommand same = ComputeCommand(J, e, 1.0, ones);
  ControlOptions diag = o;
  diag.axis_gains = {2.0, 0.5, 1.0, 0.0, 3.0, 1.0};
  const ControlCommand scaled = ComputeCommand(J, e, 1.0, diag);
  const Eigen::Vector3d av(2.0, 0.5, 1.0), aw(0.0, 3.0, 1.0);
  for (int l = 0; l < 2; ++l) {
    CHECK(same.twists[l].v == plain.twists[l].v);
    CHECK(same.twists[l].w == plain.twists[l].w);
    CHECK((scaled.twists[l].v - plain.twists[l].v.cwiseProduct(av)).norm() < 1e-15);
    CHECK((scaled.twists[l].w - plain.twists[l].w.cwiseProduct(aw)).norm() < 1e-15);
    CHECK(scaled.twists[l].w.x() == 0.0);  // a zero gain switches that component off
    CHECK((scaled.twists[l].v - plain.twists[l].v).norm() > 1e-6);  // and the gains do change it
  }
  // Planar mask (vx, vy, ωz): the scaled command stays in the mask exactly.
  ControlOptions planar = diag;
  planar.mask = ActionMask::kPlanar;
  const ControlCommand p = ComputeCommand(J, e, 1.0, planar);
  for (const Twist& tw : p.twists) {
    CHECK(tw.v.z() == 0.0);
    CHECK(tw.w.x() == 0.0);
    CHECK(tw.w.y() == 0.0);
  }
  // Bad gains name the field.
  ControlOptions bad = o;
  bad.axis_gains = {1, 1, -1, 1, 1, 1};
  CHECK_THROWS_WITH(ComputeCommand(J, e, 1.0, bad), Catch::Contains("axis_gains[2]"));
  bad.axis_gains = {0, 0, 0, 0, 0, 0};
  CHECK_THROWS_WITH(ComputeCommand(J, e, 1.0, bad), Catch::Contains("at least one axis gain"));
}

TEST_CASE("ComputeCommand: masks keep masked DOFs exactly zero; saturation bounds hold", "[control]") {
  std::srand(5);
  const Eigen::MatrixXd J = Eigen::MatrixXd::Random(24, 18);  // 3 grippers
  const Eigen::VectorXd e = 5.0 * Eigen::VectorXd::Random(24);
  ControlOptions o = Unbounded();
  o.mask = ActionMask::kTranslation;
  for (const Twist& t : ComputeCommand(J, e, 1.0, o).twists) {
    CHECK(t.w == Vec3::Zero());
    CHECK(t.v.norm() > 0.0);
  }
  o.mask = ActionMask::kPlanar;
  for (const Twist& t : ComputeCommand(J, e, 1.0, o).twists) {
    CHECK(t.v.z() == 0.0);
    CHECK(t.w.x() == 0.0);
    CHECK(t.w.y() == 0.0);
  }
  o.plane_normal = Vec3(1, 1, 0);
  const Vec3 n = o.plane_normal.normalized();
  for (const Twist& t : ComputeCommand(J, e, 1.0, o).twists) {
    CHECK(std::abs(t.v.dot(n)) < 1e-15 * (1 + t.v.norm()));
    CHECK((t.w - t.w.dot(n) * n).norm() < 1e-15 * (1 + t.w.norm()));
  }
  o = ControlOptions{};
  o.max_linear_speed = 0.02;
  o.max_angular_speed = 0.1;
  const ControlCommand c = ComputeCommand(J, 100.0 * e, 1.0, o);
  CHECK(c.saturated);
  for (const Twist& t : c.twists) {
    CHECK(t.v.norm() <= 0.02 * (1 + 1e-12));
    CHECK(t.w.norm() <= 0.1 * (1 + 1e-12));
  }
}

TEST_CASE("ComputeCommand: singular and non-finite inputs give bounded finite commands; bad options throw",
          "[control]") {
  Eigen::MatrixXd J = Eigen::MatrixXd::Random(12, 12);
  J.col(4).setZero();
  J.col(10).setZero();
  const Eigen::VectorXd e = Eigen::VectorXd::Random(12);
  const ControlCommand c = ComputeCommand(J, e, 1.0, ControlOptions{});
  CHECK(c.singular);
  for (const Twist& t : c.twists) {
    CHECK(t.IsFinite());
    CHECK(t.v.norm() <= 0.05 + 1e-12);
  }
  Eigen::VectorXd bad = e;
  bad(3) = std::nan("");
  const ControlCommand z = ComputeCommand(Eigen::MatrixXd::Random(12, 12), bad, 1.0, ControlOptions{});
  for (const Twist& t : z.twists) CHECK(t.AsVector() == Eigen::Matrix<double, 6, 1>::Zero());
  ControlOptions o;
  o.gain = 0.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("servo.control.gain = 0: must be > 0"));
  o.gain = -1.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("servo.control.gain = -1"));
  o = ControlOptions{};
  o.mask = ActionMask::kPlanar;
  o.plane_normal = Vec3::Zero();
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("plane_normal"));
  CHECK_THROWS_WITH(ActionMaskFromString("diagonal"), Catch::Contains("servo.control.mask = diagonal"));
}

TEST_CASE("ShapeServo: NaN in s^c gives status non_finite and a zero command; k_p <= 0 throws", "[control]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  ServoOptions so;
  ShapeServo servo(m, MakePartition(m, sc.gripped, {}, true), so);
  Points s = m.RestNodes();
  s(1, 7) = std::nan("");
  const Points target = m.RestNodes();
  ServoInput in;
  in.s = &s;
  in.target = &target;
  in.X_WG = sc.X_WG;
  const ServoResult r = servo.Step(in);
  CHECK(r.status == ServoStatus::kNonFinite);
  REQUIRE(r.twists.size() == 2);
  for (const Twist& t : r.twists) CHECK(t.AsVector() == Eigen::Matrix<double, 6, 1>::Zero());
  CHECK_FALSE(r.Report().empty());
  so.control.gain = -0.5;
  CHECK_THROWS_WITH(ShapeServo(m, MakePartition(m, sc.gripped, {}, true), so),
                    Catch::Contains("servo.control.gain = -0.5"));
  ServoOptions so2;
  CHECK_THROWS_WITH(ShapeServo(m, MakePartition(m, sc.gripped, {}, true), so2).Step(ServoInput{}),
                    Catch::Contains("servo.input.s.cols"));
}

namespace {

struct LoopResult {
  std::vector<double> rmse;
  std::vector<ServoResult> steps;
};

LoopResult RunLoop(const lattice::LatticeModel& m, const Scene& sc, const Points& target, ServoOptions so,
                   int steps, double dt, std::vector<int> servoed = {}) {
  ArapPlant plant(m, sc);
  ShapeServo servo(m, MakePartition(m, sc.gripped, servoed, servoed.empty()), so);
  LoopResult out;
  for (int k = 0; k < steps; ++k) {
    ServoInput in;
    in.s = &plant.s();
    in.R = &plant.R();
    in.X_WG = plant.X_WG();
    in.target = &target;
    in.time = k * dt;
    const ServoResult r = servo.Step(in);
    out.rmse.push_back(r.rmse);
    out.steps.push_back(r);
    plant.Apply(r.twists, dt);
  }
  return out;
}

}  // namespace

TEST_CASE("Closed loop on the ARAP plant with exact: monotone, exponential decay at the k_p rate",
          "[control][closed_loop][slow]") {
  for (Shape sh : {Shape::kVolume, Shape::kRope}) {
    const lattice::LatticeModel m = MakeLattice(sh);
    const Scene sc = MakeGrippers(m);
    const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kBent, 0.4);
    ServoOptions so;
    so.control = Unbounded();
    so.control.gain = 1.0;
    so.converged_rmse = 1e-6;
    const double dt = 0.05;
    const LoopResult r = RunLoop(m, sc, goal.s, so, 60, dt);
    bool monotone = true;
    for (size_t k = 1; k < r.rmse.size(); ++k) monotone = monotone && r.rmse[k] < r.rmse[k - 1];
    // Discrete-time rate: e_{k+1} = (1 − k_p dt) e_k  ->  λ = −ln(1 − k_p dt)/dt = 1.026 /s.
    const double expected = -std::log(1.0 - so.control.gain * dt) / dt;
    const double rate_early = std::log(r.rmse[0] / r.rmse[20]) / (20 * dt);
    const double rate_late = std::log(r.rmse[20] / r.rmse[40]) / (20 * dt);
    std::printf("[closed loop] %s: rmse %.2f mm -> %.4f mm in %.1f s; decay rate %.3f /s (steps 0-20), %.3f /s "
                "(20-40), expected %.3f /s\n",
                Name(sh), r.rmse[0] * 1e3, r.rmse.back() * 1e3, 60 * dt, rate_early, rate_late, expected);
    CHECK(monotone);
    CHECK(rate_late == Approx(expected).epsilon(0.05));
    CHECK(rate_early == Approx(expected).epsilon(0.3));
  }
}

TEST_CASE("Closed loop: translation-only and planar masks keep masked DOFs at zero; saturation holds",
          "[control][closed_loop][slow]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kSheet);
  const Scene sc = MakeGrippers(m);
  const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kBent, 0.3);
  ServoOptions so;
  so.control.max_linear_speed = 0.02;
  so.control.max_angular_speed = 0.2;
  so.control.mask = ActionMask::kTranslation;
  LoopResult r = RunLoop(m, sc, goal.s, so, 25, 0.05);
  bool ok = true, bounded = true;
  for (const auto& st : r.steps)
    for (const Twist& t : st.twists) {
      ok = ok && t.w == Vec3::Zero();
      bounded = bounded && t.v.norm() <= 0.02 * (1 + 1e-12);
    }
  CHECK(ok);
  CHECK(bounded);
  CHECK(r.rmse.back() < r.rmse.front());
  so.control.mask = ActionMask::kPlanar;
  so.control.max_linear_speed = 0.03;
  r = RunLoop(m, sc, goal.s, so, 25, 0.05);
  ok = bounded = true;
  for (const auto& st : r.steps)
    for (const Twist& t : st.twists) {
      ok = ok && t.v.z() == 0.0 && t.w.x() == 0.0 && t.w.y() == 0.0;
      bounded = bounded && t.v.norm() <= 0.03 * (1 + 1e-12) && t.w.norm() <= 0.2 * (1 + 1e-12);
    }
  CHECK(ok);
  CHECK(bounded);
  CHECK(r.rmse.back() < r.rmse.front());
}

TEST_CASE("ShapeServo statuses: converged on a reachable target, stalled on an unreachable one",
          "[control][closed_loop][slow]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kTwisted, 0.3);
  ServoOptions so;
  so.converged_rmse = 0.001;
  so.control.max_linear_speed = 0.2;
  so.control.max_angular_speed = 2.0;
  LoopResult r = RunLoop(m, sc, goal.s, so, 120, 0.05);
  CHECK(r.steps.front().status == ServoStatus::kOk);
  CHECK(r.steps.back().status == ServoStatus::kConverged);
  // ARAP cannot stretch: a uniformly scaled lattice is unreachable -> stalled.
  const Points stretched = 1.3 * m.RestNodes();
  so.stall_window = 1.0;
  so.stall_time_constants = 1.0;  // window max(1 s, 1/k) = 1 s at k = 1/s
  r = RunLoop(m, sc, stretched, so, 80, 0.05);
  CHECK(r.steps.back().status == ServoStatus::kStalled);
  CHECK(r.steps.back().rmse > 0.005);
  for (const auto& st : r.steps)
    for (const Twist& t : st.twists) CHECK(t.IsFinite());
}

TEST_CASE("ShapeServo jacobian_every reuses J_sp between recomputations and still converges",
          "[control][closed_loop]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kBent, 0.3);
  ServoOptions so;
  so.jacobian_every = 5;
  so.control.max_linear_speed = 0.2;
  so.control.max_angular_speed = 2.0;
  const LoopResult r = RunLoop(m, sc, goal.s, so, 40, 0.05);
  for (size_t k = 0; k < r.steps.size(); ++k) CHECK((r.steps[k].jacobian_ms > 0.0) == (k % 5 == 0));
  CHECK(r.rmse.back() < 0.2 * r.rmse.front());
  so.jacobian_every = 0;
  CHECK_THROWS_WITH(so.Validate(), Catch::Contains("servo.jacobian_every = 0"));
}

TEST_CASE("ShapeServo retries only singular / non-finite Jacobians every frame, not unconverged ones",
          "[control]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kBent, 0.3);
  const Points s = m.RestNodes();
  auto calls_for = [&](JacobianStatus status) {
    int calls = 0;
    auto fn = [&](const JacobianInput&) {
      ++calls;
      JacobianResult r;
      r.status = status;
      r.J_sp = Eigen::MatrixXd::Identity(3 * static_cast<int>(p.servoed.size()), 6 * p.NumGrippers());
      return r;
    };
    ServoOptions so;
    so.jacobian_every = 5;
    ShapeServo servo(m, p, so, MakeFunctionJacobian("fake", fn));
    ServoInput si;
    si.s = &s;
    si.X_WG = sc.X_WG;
    si.target = &goal.s;
    for (int k = 0; k < 10; ++k) {
      si.time = k / 30.0;
      servo.Step(si);
    }
    return calls;
  };
  CHECK(calls_for(JacobianStatus::kOk) == 2);
  CHECK(calls_for(JacobianStatus::kNotConverged) == 2);  // used until the next scheduled update
  CHECK(calls_for(JacobianStatus::kSingular) == 10);     // negative control: retried every frame
}

namespace {

// Time of the first kStalled step when the servoed error follows rmse(t) = f(t)·rmse(0)
// (s = s* + f(t)·(s0 − s*), fed in open loop at 30 Hz up to t_end); −1 if it never stalls.
template <class F>
double FirstStall(const ServoOptions& so, F f, double t_end) {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  const Equilibrium goal = MakeEquilibrium(m, sc, Deform::kBent, 0.3);
  auto fn = [&](const JacobianInput&) {
    JacobianResult r;
    r.J_sp = Eigen::MatrixXd::Identity(3 * static_cast<int>(p.servoed.size()), 6 * p.NumGrippers());
    return r;
  };
  ShapeServo servo(m, p, so, MakeFunctionJacobian("fake", fn));
  ServoInput si;
  si.X_WG = sc.X_WG;
  si.target = &goal.s;
  for (int k = 0; k / 30.0 <= t_end; ++k) {
    si.time = 100.0 + k / 30.0;  // the servo's clock starts at its first step, not at 0
    const Points s = goal.s + f(k / 30.0) * (m.RestNodes() - goal.s);
    si.s = &s;
    if (servo.Step(si).status == ServoStatus::kStalled) return k / 30.0;
  }
  return -1.0;
}

}  // namespace

TEST_CASE("ShapeServo stall window opens after the gain ramp and scales with 1/gain", "[control]") {
  ServoOptions so;
  so.converged_rmse = 0.0;
  so.control.ramp_time = 2.0;
  so.stall_window = 3.0;
  so.stall_time_constants = 3.0;
  so.stall_min_progress = 0.01;
  const double dt = 1.0 / 30.0;
  // The paper's controller at k = 0.1/s: the error first rises by 10 % while the gain ramps up,
  // then falls as exp(−k t). The old rule (a 3 s window from the first step) called this a
  // stall at 3 s (1.1·exp(−0.1) = 0.995 of the start); the rule must not.
  so.control.gain = 0.1;
  CHECK(so.StallWindow() == Approx(30.0));
  auto rise_then_decay = [](double t) { return t < 2.0 ? 1.0 + 0.05 * t : 1.1 * std::exp(-0.1 * (t - 2.0)); };
  CHECK(FirstStall(so, rise_then_decay, 60.0) < 0.0);
  // Negative controls: no progress at all stalls, exactly one window after the ramp ended.
  auto frozen = [](double) { return 1.0; };
  const double t_slow = FirstStall(so, frozen, 60.0);
  CHECK(t_slow == Approx(2.0 + 30.0).margin(dt + 1e-9));
  so.control.gain = 1.0;
  CHECK(so.StallWindow() == Approx(3.0));
  CHECK(FirstStall(so, frozen, 60.0) == Approx(2.0 + 3.0).margin(dt + 1e-9));
  // A high gain keeps the stall_window floor; the slower rotation gain sets the time constant.
  so.control.gain = 10.0;
  CHECK(so.StallWindow() == Approx(3.0));
  so.control.gain_rotation = 0.5;
  CHECK(so.StallWindow() == Approx(6.0));
  so.stall_time_constants = -1.0;
  CHECK_THROWS_WITH(so.Validate(), Catch::Contains("servo.stall_time_constants = -1"));
}
