#pragma once
/// The paper's controller (Shetab-Bushehri et al., T-RO 2023) behind ctrl::Controller:
/// a lattice built from the rest cloud p^u (§III), tracked from every camera frame by the
/// ARAP tracker (§IV), servoed by the shape servo with a selectable Jacobian (§V), with the
/// intermediate-target planner (§VII-E) when asked.
///
/// Its error estimate is the lattice RMSE over the servoed nodes to the recorded s* (what the
/// paper plots and stops on). It reports done only when the servo makes no progress at the
/// final target: whether the shape is reached is the bench's call, from the ground truth
/// (a lattice estimate below the threshold is not a true shape below it).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "softbench/arap/arap_region.h"
#include "softbench/controller/controller.h"
#include "softbench/lattice/lattice.h"
#include "softbench/servo/partition.h"
#include "softbench/servo/planner.h"
#include "softbench/servo/servo.h"
#include "softbench/tracking/tracker.h"

namespace sb::arap {

/// Builds a Jacobian provider for the servo (e.g. the bench's simulator Jacobian); null = the
/// named ARAP variant of ServoOptions::jacobian.
using JacobianFactory =
    std::function<std::unique_ptr<servo::JacobianProvider>(const lattice::LatticeModel&, const servo::NodePartition&)>;

struct ArapOptions {
  lattice::LatticeOptions lattice;
  /// Tracker weights: "auto" (= "linear" for rope/string, else "paper"), "paper", "camera"
  /// (LatticeFitOptions::CameraTuned), "linear" (tracking::LinearObjectFit).
  std::string weights = "auto";
  /// Match-then-fit rounds per frame for linear objects (rope, string); others use the
  /// paper's 1. One round lets the tracked rope slide along its axis (see arap_controller.cpp).
  int linear_correspondence_rounds = 3;
  /// Per-option tracker settings over the weights' and the object kind's (scenario `tracking`).
  tracking::TrackerOverrides tracker_overrides;
  RegionOptions region;
  int nodes_per_gripper = 8;     ///< lattice nodes held by each gripper (the paper: 8)
  servo::ServoOptions servo;     ///< Jacobian, control law, stall rule
  /// Planner: "none" | "targets" (snapshots of the initial path at `planner_targets` seconds,
  /// servoed in reverse before s*) | "auto" (ARAP interpolation, unwrap on stall).
  std::string planner = "none";
  std::vector<double> planner_targets;  ///< [s] along the initial path
  double planner_switch_rmse = 0.015;   ///< [m]
  JacobianFactory jacobian_factory;     ///< required when servo.jacobian = "sim"
  /// Diagnostics only: Jacobian variants evaluated at the same state every servo step, beside
  /// the one the control law uses (steps.csv columns sigma_min_<v>, sigma_max_<v>,
  /// and descent_<v>; jacobian_probe.h). Empty: no extra columns.
  std::vector<std::string> probe_jacobians;
  void Validate() const;                ///< throws std::invalid_argument naming the field
};

class JacobianProbe;

class ArapController final : public ctrl::Controller {
 public:
  explicit ArapController(ArapOptions options);
  ~ArapController() override;

  void Begin(const ctrl::EpisodeInfo& info) override;
  void OnGrasp(const ctrl::Grasp& grasp) override;
  ctrl::Report Observe(const ctrl::Observation& frame) override;
  void OnDesiredShape() override;
  void OnServoStart() override;
  ctrl::Action Act(double time) override;
  const Points* ObjectEstimate() const override;
  ctrl::Drawing Draw() const override;

  void SetJacobianFactory(JacobianFactory f) { opt_.jacobian_factory = std::move(f); }

  // Read access for studies of the paper's Jacobians (the bench's `jacobians` command).
  const lattice::LatticeModel& Model() const { return *model_; }
  const tracking::Tracker& Tracking() const { return *tracker_; }
  /// Valid after OnServoStart.
  const servo::NodePartition& Partition() const { return *partition_; }
  /// The target the next Act servoes towards (s* until the planner switches).
  const Points* Target() const { return target_; }
  const std::vector<int>& ServoedNodes() const { return servoed_; }

 private:
  double Estimate() const;

  ArapOptions opt_;
  ctrl::EpisodeInfo info_;
  std::optional<lattice::LatticeModel> model_;
  std::optional<tracking::Tracker> tracker_;
  tracking::CameraView view_;
  std::vector<std::vector<int>> gripped_;
  std::vector<int> servoed_;
  std::optional<Points> s_star_;
  std::vector<Points> snapshots_;
  size_t next_snapshot_ = 0;
  std::vector<double> wanted_;     // planner_targets, sorted
  std::vector<Isometry3> X_WG_;    // the last frame's gripper poses
  std::optional<servo::NodePartition> partition_;
  std::optional<servo::ShapeServo> servo_;
  std::optional<servo::TargetPlanner> planner_;
  const Points* target_ = nullptr;
  int target_index_ = 0;
  bool at_final_ = true;
  bool last_stalled_ = false;
  std::unique_ptr<JacobianProbe> probe_;
};

}  // namespace sb::arap
