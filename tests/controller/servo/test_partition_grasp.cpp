// Node partition functions and validation, grasp matrix (eq. 26–28) against SE(3) finite
// differences, Jacobian registry.
#include <catch2/catch.hpp>

#include "servo_fixtures.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

TEST_CASE("Grasp matrix: G v_p equals central differences of gripped nodes under IntegrateTwist", "[grasp]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kSheet);
  const Scene sc = MakeGrippers(m, 3, 5);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  std::vector<Vec3> origins;
  std::vector<Isometry3> X;
  for (int l = 0; l < 3; ++l) {
    Isometry3 Xl = Isometry3::Identity();
    Xl.linear() = Eigen::AngleAxisd(0.3 * l + 0.2, Vec3(1, -1, 2).normalized()).toRotationMatrix();
    Xl.translation() = sc.X_WG[l].translation() + Vec3(0.01, 0.02, 0.03 * l);  // origin off the nodes
    X.push_back(Xl);
    origins.push_back(Xl.translation());
  }
  const Eigen::MatrixXd G = GraspMatrix(p, m.RestNodes(), origins);
  REQUIRE(G.rows() == 3 * p.NumGripped());
  REQUIRE(G.cols() == 18);
  Eigen::VectorXd vp(18);
  vp << 0.1, -0.2, 0.05, 0.7, -0.3, 0.4, 0.0, 0.3, 0.1, -0.2, 0.5, 0.1, 0.2, 0.2, -0.1, 0.3, 0.3, -0.6;
  // dt = 1e-5 s: central-difference error O(dt²·|w|²·|r|) ~ 1e-11 m/s.
  const double dt = 1e-5;
  Eigen::VectorXd fd(G.rows());
  int row = 0;
  for (int l = 0; l < 3; ++l) {
    const Twist V = Twist::FromVector(vp.segment<6>(6 * l));
    const Isometry3 Tp = IntegrateTwist(X[l], V, dt) * X[l].inverse();
    const Isometry3 Tm = IntegrateTwist(X[l], V, -dt) * X[l].inverse();
    for (int n : p.gripped[l]) {
      const Vec3 s = m.RestNodes().col(n);
      fd.segment<3>(row) = (Tp * s - Tm * s) / (2 * dt);
      row += 3;
    }
  }
  CHECK((G * vp - fd).norm() < 1e-9 * fd.norm());
  // Negative control: the opposite sign of the rotation block ([r]× instead of −[r]×).
  Eigen::MatrixXd Gw = G;
  for (int r = 0; r < Gw.rows(); r += 3)
    for (int l = 0; l < 3; ++l) Gw.block<3, 3>(r, 6 * l + 3) *= -1.0;
  CHECK((Gw * vp - fd).norm() > 1e-3 * fd.norm());
}

TEST_CASE("Partition validation names field and value", "[partition]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kRope);
  const Scene sc = MakeGrippers(m);
  CHECK_THROWS_WITH(MakePartition(m, {}, {1}), Catch::Contains("servo.partition.grippers = 0"));
  CHECK_THROWS_WITH(MakePartition(m, {sc.gripped[0], {}}, {}, true), Catch::Contains("servo.partition.gripped[1].size = 0"));
  CHECK_THROWS_WITH(MakePartition(m, sc.gripped, {}), Catch::Contains("servo.partition.servoed.size = 0"));
  CHECK_THROWS_WITH(MakePartition(m, sc.gripped, {sc.gripped[1][2]}),
                    Catch::Contains("servo.partition.servoed = " + std::to_string(sc.gripped[1][2])) &&
                        Catch::Contains("also gripped"));
  CHECK_THROWS_WITH(MakePartition(m, {{0, 1}, {1}}, {5}), Catch::Contains("gripped twice"));
  CHECK_THROWS_WITH(MakePartition(m, {{0}}, {m.NumNodes()}), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(NearestNodes(m.RestNodes(), {}, 8), Catch::Contains("servo.grippers = 0"));
  CHECK_THROWS_WITH(NearestNodes(m.RestNodes(), {Vec3::Zero()}, 0), Catch::Contains("= 0"));
  CHECK_THROWS(NodesInSections(m, 3, 5, {1}));
  CHECK_THROWS(NodesInSections(m, 0, 5, {6}));
  CHECK_THROWS_WITH(MakeJacobian("nope", m, MakePartition(m, sc.gripped, {}, true)),
                    Catch::Contains("servo.jacobian = nope") && Catch::Contains("exact"));
}

TEST_CASE("Partition helpers: nearest nodes, sections, surface; full servoing has no free nodes", "[partition]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kRope);  // 15×3×3
  const Scene sc = MakeGrippers(m);
  REQUIRE(sc.gripped.size() == 2);
  for (const auto& g : sc.gripped) CHECK(g.size() == 8);
  for (int n : sc.gripped[0]) CHECK(m.GridIndex(n)[0] == 0);
  for (int n : sc.gripped[1]) CHECK(m.GridIndex(n)[0] == 14);
  const NodePartition full = MakePartition(m, sc.gripped, {}, true);
  CHECK(full.free.empty());
  CHECK(static_cast<int>(full.servoed.size()) == m.NumNodes() - 16);
  // T2.2: sections 2 and 4 of 5 -> grid x in [3, 5] and [9, 11]: 2 × 3 × 9 nodes, disjoint regions.
  const auto sec = NodesInSections(m, 0, 5, {2, 4});
  CHECK(sec.size() == 54);
  for (int n : sec) {
    const int ix = m.GridIndex(n)[0];
    CHECK(((ix >= 3 && ix <= 5) || (ix >= 9 && ix <= 11)));
  }
  CHECK(NodesInSections(m, 0, 5, {2, 3, 4}).size() == 81);  // middle 3 of 5
  const auto surf = OuterSurfaceNodes(m);
  CHECK(surf.size() == static_cast<size_t>(m.NumNodes() - 13));  // all but the 13 interior nodes
  const NodePartition part = MakePartition(m, sc.gripped, sec);
  CHECK(part.free.size() == static_cast<size_t>(m.NumNodes() - 16 - 54));
  CHECK(JacobianNames().size() >= 5);
}

TEST_CASE("Jacobian registry: every registered name builds through MakeJacobian, except the runner's", "[jacobian]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  const std::vector<std::string> names = JacobianNames();
  for (const auto& v : kJacobianVariants) {
    INFO(v.name);
    CHECK(std::count(names.begin(), names.end(), std::string(v.name)) == 1);
    if (v.Has(kRunnerProvided)) {
      CHECK_THROWS_WITH(MakeJacobian(v.name, m, p), Catch::Contains("provided by the episode runner"));
    } else {
      const auto J = MakeJacobian(v.name, m, p);
      REQUIRE(J != nullptr);
      CHECK(J->Name() == v.name);  // the factory column builds the variant its line names
    }
  }
  CHECK(FindJacobianVariant("sim") != nullptr);
  CHECK(JacobianHas("sim", kPrivileged));
  CHECK_FALSE(JacobianHas("exact", kPrivileged));
  CHECK(FindJacobianVariant("no-such") == nullptr);
  CHECK_THROWS_WITH(MakeJacobian("no-such", m, p), Catch::Contains("servo.jacobian = no-such: must be one of paper"));
}

TEST_CASE("External providers: function hook, registry, gripper finite differences on SE(3)", "[jacobian]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const Equilibrium eq = MakeEquilibrium(m, sc, Deform::kBent, 0.4);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  // A stand-in for the bench's "sim": the ARAP solve measured through the generic hook.
  const std::vector<int> fixed = p.AllGripped();
  auto solver = std::make_shared<lattice::ArapSolver>(m, fixed);
  RegisterJacobian("arap-fd", [solver, fixed](const lattice::LatticeModel& model, const NodePartition& part,
                                              const JacobianOptions&) {
    return MakeFunctionJacobian("arap-fd", [&model, part, solver, fixed](const JacobianInput& in) {
      // Gripped nodes ride with their gripper, relative to the input poses.
      return GripperFiniteDifferences(in.X_WG, static_cast<int>(part.servoed.size()), 1e-5, 1e-4,
                                      [&](const std::vector<Isometry3>& X) {
                                        Points pos(3, fixed.size());
                                        int k = 0;
                                        for (int l = 0; l < part.NumGrippers(); ++l) {
                                          const Isometry3 T = X[l] * in.X_WG[l].inverse();
                                          for (int n : part.gripped[l]) pos.col(k++) = T * Vec3(in.s->col(n));
                                        }
                                        Points s = *in.s;
                                        lattice::ArapSolveOptions o{20000, 1e-13};
                                        solver->Solve(pos, &s, nullptr, o);
                                        Points out(3, part.servoed.size());
                                        for (size_t a = 0; a < part.servoed.size(); ++a) out.col(a) = s.col(part.servoed[a]);
                                        return out;
                                      });
    });
  });
  auto J = MakeJacobian("arap-fd", m, p);
  JacobianInput in;
  in.s = &eq.s;
  in.R = &eq.R;
  in.X_WG = eq.X_WG;
  const JacobianResult fd = J->Compute(in);
  REQUIRE(fd.status == JacobianStatus::kOk);
  CHECK(fd.cost_ms > 0.0);
  const JacobianResult ex = MakeJacobian("exact", m, p)->Compute(in);
  CHECK(RelErr(ex.J_sp, fd.J_sp) < 1e-5);
  CHECK(RelErr(MakeJacobian("laplacian", m, p)->Compute(in).J_sp, fd.J_sp) > 1e-2);  // negative control
}
