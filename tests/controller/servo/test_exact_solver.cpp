// "exact" with ExactSolver::kRefine (stale LDLᵀ factors + iterative refinement) against the
// direct refactorisation on a slowly moving ARAP plant; option validation.
#include <catch2/catch.hpp>
#include <cstdio>
#include <stdexcept>

#include "arap_plant.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/servo.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

struct Frame {
  Points s;
  lattice::Rotations R;
  std::vector<Isometry3> X_WG;
};

// The last gripper bends and pulls slowly (a few mm and ~0.5° per frame), the first holds.
std::vector<Frame> SlowTrajectory(const lattice::LatticeModel& m, const Scene& sc, int frames) {
  ArapPlant plant(m, sc);
  std::vector<Twist> V(sc.X_WG.size());
  V.back().v = Vec3(-0.03, 0.0, 0.02);
  V.back().w = Vec3(0.0, 0.3, 0.05);
  std::vector<Frame> out;
  for (int k = 0; k < 10 + frames; ++k) {  // 10 frames to leave the (special) rest shape
    plant.Apply(V, 1.0 / 30.0);
    if (k >= 10) out.push_back({plant.s(), plant.R(), plant.X_WG()});
  }
  return out;
}

JacobianInput Input(const Frame& f) {
  JacobianInput in;
  in.s = &f.s;
  in.R = &f.R;
  in.X_WG = f.X_WG;
  return in;
}

}  // namespace

TEST_CASE("exact refine matches direct to 1e-9 on a moving plant; stale factors alone do not", "[jacobian]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  const std::vector<Frame> fr = SlowTrajectory(m, sc, 6);
  for (bool jsg : {true, false}) {
    ExactJacobianOptions od;
    od.solver = ExactSolver::kDirect;
    od.compute_jsg = jsg;
    ExactJacobianOptions orf = od;
    orf.solver = ExactSolver::kRefine;
    orf.max_refinements = 20;  // so that the stale factors are used on every frame here
    // Negative control: the stale factors with (almost) no refinement: at most 2 steps and a
    // loose tolerance.
    ExactJacobianOptions oloose = orf;
    oloose.tolerance = 1e-3;
    oloose.max_refinements = 2;
    auto direct = MakeExactJacobian(m, p, od);
    auto refine = MakeExactJacobian(m, p, orf);
    auto loose = MakeExactJacobian(m, p, oloose);
    int stale_frames = 0, loose_stale = 0;
    double worst = 0.0, loose_worst = 0.0, frame_change = 0.0;
    Eigen::MatrixXd prev;
    for (const Frame& f : fr) {
      const JacobianResult d = direct->Compute(Input(f));
      const JacobianResult r = refine->Compute(Input(f));
      const JacobianResult l = loose->Compute(Input(f));
      REQUIRE(d.status == JacobianStatus::kOk);
      REQUIRE(r.status == JacobianStatus::kOk);
      REQUIRE(l.status == JacobianStatus::kOk);
      ExactSolveStats sd, sr, sl;
      REQUIRE(GetExactSolveStats(*direct, &sd));
      REQUIRE(GetExactSolveStats(*refine, &sr));
      REQUIRE(GetExactSolveStats(*loose, &sl));
      CHECK(sd.refactored);
      CHECK(sd.refinements == 0);
      if (!sr.refactored) ++stale_frames;
      if (!sl.refactored) ++loose_stale;
      const double e = RelErr(r.J_sp, d.J_sp);
      worst = std::max(worst, jsg ? std::max(e, RelErr(r.J_sg, d.J_sg)) : e);
      if (!sl.refactored) loose_worst = std::max(loose_worst, RelErr(l.J_sp, d.J_sp));
      if (prev.size() > 0) frame_change = std::max(frame_change, RelErr(prev, d.J_sp));
      prev = d.J_sp;
    }
    std::printf("[exact-solver] J_sg %d: refine vs direct max rel. error %.2e (%d/%zu frames on stale factors); "
                "loose (<= 2 steps, tol 1e-3) %.2e; J_sp change per frame %.2e\n",
                jsg, worst, stale_frames, fr.size(), loose_worst, frame_change);
    CHECK(stale_frames >= static_cast<int>(fr.size()) - 1);  // only the first call factors
    CHECK(worst < 1e-9);
    REQUIRE(loose_stale >= 1);
    CHECK(loose_worst > 1e-7);  // the refinement is what makes the stale factors exact
    CHECK(frame_change > 1e-4);  // and the frames differ: reusing J itself would be far off
  }
  // Provider that is not "exact".
  ExactSolveStats st;
  CHECK_FALSE(GetExactSolveStats(*MakeLaplacianJacobian(m, p), &st));
}

TEST_CASE("exact refine falls back to a refactorisation when the factors are too stale", "[jacobian]") {
  const lattice::LatticeModel m = MakeLattice(Shape::kVolume);
  const Scene sc = MakeGrippers(m);
  const NodePartition p = MakePartition(m, sc.gripped, {}, true);
  const Equilibrium a = MakeEquilibrium(m, sc, Deform::kBent, 0.2);
  const Equilibrium b = MakeEquilibrium(m, sc, Deform::kTwisted, 0.9);  // far from a
  ExactJacobianOptions o;
  o.solver = ExactSolver::kRefine;
  auto refine = MakeExactJacobian(m, p, o);
  ExactJacobianOptions od = o;
  od.solver = ExactSolver::kDirect;
  JacobianInput ia{&a.s, &a.R, a.X_WG}, ib{&b.s, &b.R, b.X_WG};
  refine->Compute(ia);
  const JacobianResult r = refine->Compute(ib);
  ExactSolveStats st;
  REQUIRE(GetExactSolveStats(*refine, &st));
  CHECK(st.refactored);
  CHECK(st.refinements >= 1);  // it tried, saw the contraction, gave up
  REQUIRE(r.status == JacobianStatus::kOk);
  CHECK(RelErr(r.J_sp, MakeExactJacobian(m, p, od)->Compute(ib).J_sp) < 1e-12);
}

TEST_CASE("exact solver options are validated", "[jacobian]") {
  CHECK(ExactSolverFromString("direct") == ExactSolver::kDirect);
  CHECK(ExactSolverFromString("refine") == ExactSolver::kRefine);
  CHECK_THROWS_AS(ExactSolverFromString("pcg"), std::invalid_argument);
  CHECK(std::string(ToString(ExactSolver::kRefine)) == "refine");
  ExactJacobianOptions o;
  CHECK_NOTHROW(o.Validate());
  o.tolerance = 0.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("jacobian.exact.tolerance"));
  o = ExactJacobianOptions{};
  o.max_refinements = 0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("jacobian.exact.max_refinements"));
  ServoOptions so;
  so.jacobian_options.exact.tolerance = 1.0;
  CHECK_THROWS_WITH(so.Validate(), Catch::Contains("servo.jacobian.exact.tolerance"));
}
