#include "softbench/sim/sim_cost.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "softbench/common/check.h"
#include "softbench/sim/sag_study.h"

namespace sb::sim {
namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

SimStatus Worst(SimStatus a, SimStatus b) { return static_cast<int>(a) > static_cast<int>(b) ? a : b; }

// A world holding both ends of the default object, settled from rest.
struct Fixture {
  std::unique_ptr<SimWorld> world;
  int settle_steps = 0;
  SimStatus status = SimStatus::kOk;

  Fixture(const ObjectSpec& spec, const WorldOptions& wo, const SettleOptions& settle)
      : world(std::make_unique<SimWorld>(spec, wo)) {
    for (int end = 0; end < 2; ++end) {
      const std::vector<int> nodes = SagGripNodes(spec, world->mesh(), end, 0.0);
      Isometry3 X = Isometry3::Identity();
      for (int i : nodes) X.translation() += world->mesh().rest_nodes_W.col(i);
      X.translation() /= static_cast<double>(nodes.size());
      world->AddGripper({end == 0 ? "end0" : "end1", X, GraspSelector{nodes, 0, 0.0}});
    }
    const StepResult r = world->Settle(settle);
    settle_steps = r.steps;
    status = r.status;
  }
};

// The timed dynamic phase on a clone of the settled fixture; returns wall ms per sim s and
// adds the clone's CG work to `f`.
double TimeDynamics(const SimWorld& settled, const SimCostOptions& o, SimCostFigures* f) {
  const std::unique_ptr<SimWorld> w = settled.Clone();
  const std::vector<Twist> V = {Twist{Vec3(0, 0, 0.05), Vec3(0, 0.3, 0)}, Twist{Vec3(-0.05, 0, 0.05), Vec3(0, -0.3, 0)}};
  const auto t0 = Clock::now();
  w->SetAllGripperTwists(V);
  StepResult a = w->Advance(o.command_time);
  w->SetAllGripperTwists({Twist{}, Twist{}});
  StepResult b = a.ok() ? w->Advance(o.hold_time) : a;
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const SolverStats s = w->solver_stats();
  const double steps = std::max(1L, s.steps);
  f->cg_iterations_per_step = s.cg_iterations / steps;
  f->cg_capped_fraction = s.cg_solves > 0 ? double(s.cg_capped) / double(s.cg_solves) : 0.0;
  f->factorizations_per_step = s.factorizations / steps;
  f->status = Worst(f->status, Worst(a.status, b.status));
  return ms / (a.sim_time + (a.ok() ? b.sim_time : 0.0));
}

}  // namespace

void SimCostOptions::Validate(const std::string& p) const {
  if (!(dt > 0.0 && dt <= 1.0)) InvalidArgument(p + ".dt", dt, "must be in (0, 1] s");
  if (!(command_time > 0.0)) InvalidArgument(p + ".command_time", command_time, "must be > 0");
  if (!(hold_time >= 0.0)) InvalidArgument(p + ".hold_time", hold_time, "must be >= 0");
  if (repeats < 1) InvalidArgument(p + ".repeats", repeats, "must be >= 1");
  equilibrium.Validate(p + ".equilibrium");
}

SimCostRow MeasureSimCost(ObjectKind kind, const SimCostOptions& o) {
  o.Validate();
  const ObjectSpec spec = DefaultSpec(kind);
  WorldOptions shipped;
  shipped.dt = o.dt;
  WorldOptions reference = shipped;
  reference.cg_preconditioner = o.reference;

  SimCostRow row;
  row.kind = kind;
  Fixture ref(spec, reference, o.equilibrium), now(spec, shipped, o.equilibrium);
  row.nodes = now.world->NumNodes();
  row.tets = now.world->mesh().NumTets();
  row.reference.settle_steps = ref.settle_steps;
  row.reference.status = ref.status;
  row.shipped.settle_steps = now.settle_steps;
  row.shipped.status = now.status;
  row.equilibrium_difference =
      (now.world->NodePositions() - ref.world->NodePositions()).colwise().norm().maxCoeff();

  std::vector<double> ms_ref, ms_now;
  for (int k = 0; k < o.repeats; ++k) {
    ms_ref.push_back(TimeDynamics(*ref.world, o, &row.reference));
    ms_now.push_back(TimeDynamics(*now.world, o, &row.shipped));
  }
  row.reference.ms_per_sim_second = Median(ms_ref);
  row.shipped.ms_per_sim_second = Median(ms_now);
  return row;
}

}  // namespace sb::sim
