#pragma once
/// Cost of the ground truth per object kind, against a reference solver setting, in one
/// process (the `sim` section of `softbench perf`): so a change to the simulator can be
/// compared with what it replaces on the same machine and load.
///
/// Fixture: the default object (DefaultSpec) held at both ends (SagGripNodes), the shipped
/// WorldOptions except `dt` and the preconditioner. Per setting:
///  1. equilibrium: settle from rest with a tight criterion (`equilibrium`); the two
///     settings' node positions are compared (max node distance);
///  2. dynamics, timed: from that equilibrium, the sag study's command (5 cm/s up and
///     0.3 rad/s about y at one end, mirrored at the other) for `command_time`, then hold
///     still for `hold_time`. Wall time per simulated second and the CG work per step.
/// The timed phases of the two settings alternate (reference first), `repeats` times; the
/// medians are reported. Wall time depends on machine load; CG counts do not.
#include <string>
#include <vector>

#include "softbench/sim/object.h"
#include "softbench/sim/world.h"

namespace sb::sim {

struct SimCostOptions {
  double dt = WorldOptions{}.dt;  ///< [s]
  double command_time = 1.0;      ///< [s]
  double hold_time = 1.0;         ///< [s]
  int repeats = 3;                ///< timed runs per setting (alternating)
  CgPreconditioner reference = CgPreconditioner::kNone;  ///< what the shipped setting is compared with
  /// Tight settle for the equilibria (the default criterion stops ~0.1 mm early on slow
  /// bodies): 10 µm/s and 1 µm over 0.5 s. (1e-7 m was not reached by the convoluted foam
  /// within 60 s with either solver; their positions then agreed to < 0.1 µm.)
  SettleOptions equilibrium{1e-5, 10, 0.5, 1e-6, 20.0};
  void Validate(const std::string& prefix = "sim_cost") const;
};

/// One setting's figures.
struct SimCostFigures {
  double ms_per_sim_second = 0.0;    ///< median wall [ms] per simulated [s], dynamic phase
  double cg_iterations_per_step = 0.0;
  double cg_capped_fraction = 0.0;   ///< solves stopped at the cap [-]
  double factorizations_per_step = 0.0;
  int settle_steps = 0;              ///< steps of the tight settle from rest
  SimStatus status = SimStatus::kOk; ///< worst of settle and dynamics
};

struct SimCostRow {
  ObjectKind kind = ObjectKind::kFoamBlock;
  int nodes = 0, tets = 0;
  SimCostFigures shipped, reference;
  double equilibrium_difference = 0.0;  ///< max node distance between the two equilibria [m]
  double speedup() const { return reference.ms_per_sim_second / shipped.ms_per_sim_second; }
};

SimCostRow MeasureSimCost(ObjectKind kind, const SimCostOptions& options = {});

}  // namespace sb::sim
