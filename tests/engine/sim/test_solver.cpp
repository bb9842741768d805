// The preconditioned step solve (WorldOptions::cg_preconditioner = kStepCholesky) against
// Bullet's unpreconditioned CG: same equilibria, few iterations, determinism and clones.
#include <catch2/catch.hpp>

#include <cstring>

#include "softbench/sim/sag_study.h"
#include "softbench/sim/sim_cost.h"
#include "softbench/sim/world.h"

using namespace sb;
using namespace sb::sim;

namespace {

bool BitIdentical(const Points& a, const Points& b) {
  return a.cols() == b.cols() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

void HoldBothEnds(SimWorld* w) {
  for (int end = 0; end < 2; ++end) {
    const auto nodes = SagGripNodes(w->spec(), w->mesh(), end, 0.0);
    Isometry3 X = Isometry3::Identity();
    for (int i : nodes) X.translation() += w->mesh().rest_nodes_W.col(i);
    X.translation() /= static_cast<double>(nodes.size());
    w->AddGripper({end ? "right" : "left", X, GraspSelector{nodes, 0, 0.0}});
  }
}

const std::vector<Twist> kCommand = {Twist{Vec3(0, 0, 0.05), Vec3(0, 0.3, 0)}, Twist{Vec3(-0.05, 0, 0.05), Vec3(0, -0.3, 0)}};

const std::vector<ObjectKind> kKinds = {ObjectKind::kRope,      ObjectKind::kString,   ObjectKind::kCloth,
                                        ObjectKind::kPaper,     ObjectKind::kFoamBlock, ObjectKind::kShoeSole,
                                        ObjectKind::kFoamCylinder, ObjectKind::kConvolutedFoam};

}  // namespace

TEST_CASE("the assembled step matrix is Bullet's: a fresh factor solves in one CG iteration", "[sim][solver]") {
  // The first solve always factors the current step's matrix; if the assembly differed from
  // Bullet's matrix-free operator, CG would need more than one iteration to its tolerance.
  // The cloth's bending links are left out of it on purpose (bullet_forces.h): up to two.
  for (ObjectKind kind : kKinds) {
    for (bool table : {false, true}) {
      CAPTURE(ToString(kind), table);
      WorldOptions wo;
      wo.table.enabled = table;
      wo.table.height = 0.0;  // the lowest nodes start 1 mm (the margin) inside the contact
      SimWorld w(DefaultSpec(kind), wo);
      HoldBothEnds(&w);
      w.SetAllGripperTwists(kCommand);
      w.Advance(wo.dt);
      const SolverStats s = w.solver_stats();
      CHECK(s.cg_solves == 1);
      CHECK(s.cg_iterations <= (kind == ObjectKind::kCloth ? 2 : 1));
      CHECK(s.factorizations == 1);
    }
  }
}

TEST_CASE("kept factors: a few CG iterations per step, never at the cap, through a command", "[sim][solver]") {
  for (ObjectKind kind : kKinds) {
    CAPTURE(ToString(kind));
    WorldOptions wo;
    wo.dt = 1.0 / 60.0;
    SimWorld w(DefaultSpec(kind), wo);
    HoldBothEnds(&w);
    w.SetAllGripperTwists(kCommand);
    REQUIRE(w.Advance(0.5).ok());
    const SolverStats s = w.solver_stats();
    CHECK(s.cg_capped == 0);
    CHECK(s.IterationsPerSolve() <= 8.0);
    CHECK(s.factorizations <= s.cg_solves);
  }
}

TEST_CASE("unpreconditioned CG (the reference) runs into its cap on the rope", "[sim][solver]") {
  WorldOptions wo;
  wo.cg_preconditioner = CgPreconditioner::kNone;
  SimWorld w(RopeSpec(), wo);
  HoldBothEnds(&w);
  w.SetAllGripperTwists(kCommand);
  w.Advance(5 * wo.dt);
  const SolverStats s = w.solver_stats();
  CHECK(s.factorizations == 0);
  CHECK(s.cg_capped == s.cg_solves);
  CHECK(s.cg_iterations == 5L * s.cg_cap);
}

TEST_CASE("preconditioned steps are deterministic, and clones with a kept factor continue bit-identically",
          "[sim][solver][determinism]") {
  for (ObjectKind kind : {ObjectKind::kRope, ObjectKind::kCloth, ObjectKind::kFoamBlock}) {
    CAPTURE(ToString(kind));
    auto run = [&] {
      auto w = std::make_unique<SimWorld>(DefaultSpec(kind));
      HoldBothEnds(w.get());
      w->SetAllGripperTwists(kCommand);
      w->Advance(0.1);
      return w;
    };
    auto a = run(), b = run();
    CHECK(BitIdentical(a->NodePositions(), b->NodePositions()));
    // a factor made some steps ago is in use here; the clone must use the same one
    auto c = a->Clone();
    a->Advance(0.1);
    c->Advance(0.1);
    CHECK(BitIdentical(a->NodePositions(), c->NodePositions()));
    CHECK(BitIdentical(a->NodeVelocities(), c->NodeVelocities()));
  }
}

TEST_CASE("equilibria match the unpreconditioned solver within 0.1 mm (held at both ends, tight settle)",
          "[sim][solver][slow]") {
  for (ObjectKind kind : kKinds) {
    CAPTURE(ToString(kind));
    SimCostOptions o;
    o.command_time = 0.1;
    o.hold_time = 0.0;
    o.repeats = 1;
    const SimCostRow r = MeasureSimCost(kind, o);
    CHECK(r.shipped.status != SimStatus::kDiverged);
    CHECK(r.reference.status != SimStatus::kDiverged);
    CHECK(r.equilibrium_difference < 1e-4);
    CHECK(r.shipped.cg_capped_fraction == 0.0);
  }
}

TEST_CASE("cantilever sag matches the unpreconditioned solver within 1 %", "[sim][solver][sag][slow]") {
  // The sag study's fixture (the sag-vs-stiffness table), at the default stiffness.
  for (ObjectKind kind : {ObjectKind::kFoamBlock, ObjectKind::kPaper, ObjectKind::kShoeSole}) {
    CAPTURE(ToString(kind));
    SagStudyOptions so;
    so.settle = SimCostOptions{}.equilibrium;
    const double k = Stiffness(DefaultSpec(kind));
    const double now = RunSagStudy(DefaultSpec(kind), {k}, so).at(0).sag;
    so.world.cg_preconditioner = CgPreconditioner::kNone;
    const double ref = RunSagStudy(DefaultSpec(kind), {k}, so).at(0).sag;
    CHECK(now == Approx(ref).epsilon(0.01));
    CHECK(std::abs(now - ref) < 1e-4);
  }
}
