// The arap controller's Jacobian probe (diagnostic steps.csv columns): σ_min of the masked J_sp
// as the control law sees it, and the descent cosine of a command, against hand-made cases.
#include <catch2/catch.hpp>

#include <cmath>

#include "servo_fixtures.h"
#include "softbench/arap/jacobian_probe.h"
#include "softbench/servo/control.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

double Get(const ctrl::Diagnostics& d, const std::string& name) {
  for (const auto& [n, v] : d.values)
    if (n == name) return v;
  FAIL("no diagnostic " << name);
  return NAN;
}

}  // namespace

TEST_CASE("JacobianProbe: sigma_min as the control law sees it, descent of a command", "[control]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent, 0.3);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  ServoOptions so;
  so.control.damping = 0.0;
  so.control.max_linear_speed = 0.0;
  so.control.max_angular_speed = 0.0;
  JacobianInput in;
  in.s = &eq.s;
  in.R = &eq.R;
  in.X_WG = eq.X_WG;
  const JacobianResult J = MakeJacobian("exact", m, p)->Compute(in);
  REQUIRE(J.J_sp.allFinite());
  // A reachable error e = J x: the law's command ξ = −k J⁺ e moves the nodes along −e exactly.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(J.J_sp.cols());
  x(0) = 0.01, x(4) = 0.05, x(8) = -0.02;
  const Eigen::VectorXd e = J.J_sp * x;
  const ControlCommand cmd = ComputeCommand(J.J_sp, e, 10.0, so.control);
  arap::JacobianProbe probe({"exact", "paper"}, m, p, so);
  ctrl::Diagnostics d;
  probe.Evaluate(in, e, cmd.twists, &d);
  CHECK(Get(d, "sigma_min_exact") == Approx(cmd.sigma_min).epsilon(1e-9));
  CHECK(Get(d, "sigma_max_exact") == Approx(cmd.sigma_max).epsilon(1e-9));
  CHECK(Get(d, "descent_exact") == Approx(1.0).epsilon(1e-6));
  CHECK(std::isfinite(Get(d, "sigma_min_paper")));
  CHECK(std::abs(Get(d, "descent_paper")) <= 1.0 + 1e-12);
  // Negative control: the opposite command moves away from the target.
  std::vector<Twist> away = cmd.twists;
  for (auto& t : away) t.v = -t.v, t.w = -t.w;
  ctrl::Diagnostics d2;
  probe.Evaluate(in, e, away, &d2);
  CHECK(Get(d2, "descent_exact") == Approx(-1.0).epsilon(1e-6));
  CHECK_THROWS_WITH(arap::JacobianProbe({"sim"}, m, p, so), Catch::Contains("servo.probe_jacobians = sim"));
}
