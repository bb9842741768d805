#pragma once
/// Planner of intermediate targets (paper §VII-E, and beyond).
///  - A target sequence; the active target advances when the lattice RMSE over the servoed
///    nodes falls below switch_rmse (15 mm, as in the paper) or when the servo stalls.
///  - Automatic intermediate targets by ARAP interpolation between the current and the next
///    desired lattice (ArapInterpolate), and/or an "unwrap" target (rest shape rigidly aligned
///    to the current lattice) inserted on a stall.
#include <string>
#include <vector>

#include "softbench/lattice/arap.h"

namespace sb::servo {

/// As-rigid-as-possible interpolation between lattices `from` and `to` (3×nl) at α ∈ [0, 1]:
/// per-node rest-relative rotations are interpolated geodesically on SO(3),
/// R_i(α) = R^from_i exp(α log(R^from_iᵀ R^to_i)), and the Poisson system L s = b(R(α)) is
/// solved (one node pinned); the residuals of the two end shapes are blended linearly so that
/// α = 0 and α = 1 return `from` and `to` exactly. Throws for α outside [0, 1] or shape mismatch.
Points ArapInterpolate(const lattice::LatticeModel& model, const Points& from, const Points& to, double alpha);

/// The rest lattice s^u rigidly aligned (least squares, Kabsch) to `current`: a flattened,
/// "unwrapped" target with the current placement.
Points UnwrapTarget(const lattice::LatticeModel& model, const Points& current);

/// Largest per-node rotation angle between the rest-relative rotations of a and b [rad].
double MaxRotationAngle(const lattice::LatticeModel& model, const Points& a, const Points& b);

struct PlannerOptions {
  double switch_rmse = 0.015;   ///< advance when the RMSE to the active target is below this [m].
  bool switch_on_stall = true;  ///< advance an intermediate target when the servo stalls.
  /// Automatic ARAP interpolation before each user target: number of steps =
  /// max(min_auto_steps, ceil(MaxRotationAngle / max_step_angle)); 0 disables.
  double max_step_angle = 0.0;  ///< [rad]
  int min_auto_steps = 1;
  bool unwrap_on_stall = false;  ///< insert an unwrap target on a stall (at most max_unwraps times).
  int max_unwraps = 1;
  void Validate(const std::string& prefix = "servo.planner") const;
};

struct PlannerUpdate {
  const Points* target = nullptr;  ///< active target (valid until the next Update).
  int index = 0;                   ///< position in the (expanded) sequence.
  int count = 0;                   ///< length of the expanded sequence.
  bool is_final = false;           ///< the active target is the last user target.
  bool switched = false;           ///< this update changed the active target.
  double rmse = 0.0;               ///< to the active target (before switching) [m].
  std::string event;               ///< "", "reached", "stall", "unwrap", "interpolate"
};

class TargetPlanner {
 public:
  /// targets: user targets (each 3×nl), at least one; nodes: the servoed nodes (RMSE set).
  TargetPlanner(const lattice::LatticeModel& model, std::vector<Points> targets, std::vector<int> nodes,
                PlannerOptions options = {});

  /// Call once per control step with the current lattice and whether the servo stalled.
  PlannerUpdate Update(const Points& s, bool stalled);

  /// The expanded sequence so far (user targets + generated ones), and which are generated.
  const std::vector<Points>& Sequence() const { return seq_; }
  const std::vector<std::string>& Kinds() const { return kinds_; }  ///< "user" | "interpolated" | "unwrap"

 private:
  void ExpandBefore(int index, const Points& s);  // inserts interpolations from s to seq_[index]

  const lattice::LatticeModel* model_;
  std::vector<int> nodes_;
  PlannerOptions opt_;
  std::vector<Points> seq_;
  std::vector<std::string> kinds_;
  std::vector<char> expanded_;  // per entry: interpolations already inserted before it
  int active_ = 0;
  int unwraps_ = 0;
};

}  // namespace sb::servo
