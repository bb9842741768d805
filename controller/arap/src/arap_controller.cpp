#include "softbench/arap/arap_controller.h"
#include "softbench/controller/jacobian_variants.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "softbench/arap/jacobian_probe.h"

namespace sb::arap {

void ArapOptions::Validate() const {
  if (linear_correspondence_rounds < 1)
    throw std::invalid_argument(
        fmt::format("tracking.linear_correspondence_rounds = {}: must be >= 1", linear_correspondence_rounds));
  if (nodes_per_gripper < 1)
    throw std::invalid_argument(fmt::format("nodes_per_gripper = {}: must be >= 1", nodes_per_gripper));
  if (servo::JacobianHas(servo.jacobian, servo::kRunnerProvided) && !jacobian_factory)
    throw std::invalid_argument("servo.jacobian = sim: needs the bench's simulator Jacobian (no provider given)");
  servo.Validate("servo");
  const std::vector<std::string> known = servo::JacobianNames();
  for (size_t i = 0; i < probe_jacobians.size(); ++i)
    if (servo::JacobianHas(probe_jacobians[i], servo::kRunnerProvided) || std::find(known.begin(), known.end(), probe_jacobians[i]) == known.end())
      throw std::invalid_argument(fmt::format("servo.probe_jacobians[{}] = {}: must be a Jacobian variant other than sim",
                                              i, probe_jacobians[i]));
}

ArapController::ArapController(ArapOptions options) : opt_(std::move(options)) {
  if (!servo::JacobianHas(opt_.servo.jacobian, servo::kRunnerProvided)) opt_.Validate();  // the sim provider is attached after construction
  wanted_ = opt_.planner_targets;
  std::sort(wanted_.begin(), wanted_.end());
}

ArapController::~ArapController() = default;

void ArapController::Begin(const ctrl::EpisodeInfo& info) {
  opt_.Validate();
  info_ = info;
  model_.emplace(lattice::LatticeModel::Build(info.rest_cloud, opt_.lattice));
  // Linear objects: the surface data leave the slide along the axis unobservable, and one
  // match-then-fit round per frame (the paper) lets the lattice stretch in the middle and
  // compress at the ends while the simulated rope stays inextensible (T1.2 seed 3, ci
  // settings: tracked segment lengths 0.8-1.12 x rest, 12 mm tracking RMSE, 11.7 mm of it
  // tangential; the servo then chased the slip). Re-matching from the deformed shape
  // (3 rounds) halved the slip; other objects keep the paper's single round. They also take
  // a stiffer ARAP prior (tracking::LinearObjectFit(): Γ = 1, λ = 2): the paper's Γ = 0.1 let
  // the tracked lattice drift in the modes the thin rope's surface barely observes.
  const tracking::TrackerOptions to =
      tracking::TrackerOptionsFor(info.object_kind, opt_.weights, opt_.linear_correspondence_rounds,
                                    opt_.tracker_overrides);
  tracker_.emplace(*model_, to, Isometry3::Identity());
  view_.K = info.camera.K;
  view_.X_WC = info.camera.X_WC;
}

// Tracker reset to the rest lattice; the nodes nearest each gripper become known.
void ArapController::OnGrasp(const ctrl::Grasp& grasp) {
  tracker_->Reset(model_->RestNodes());
  std::vector<Vec3> origins;
  for (const auto& X : grasp.X_WG) origins.push_back(X.translation());
  gripped_ = servo::NearestNodes(model_->RestNodes(), origins, opt_.nodes_per_gripper);
  for (size_t g = 0; g < gripped_.size(); ++g)
    tracker_->SetKnownNodes(static_cast<int>(g), gripped_[g], grasp.X_WG[g]);
  X_WG_ = grasp.X_WG;
}

double ArapController::Estimate() const {
  return s_star_ ? servo::LatticeRmse(tracker_->LatticeShape(), *s_star_, servoed_)
                 : std::numeric_limits<double>::quiet_NaN();
}

ctrl::Report ArapController::Observe(const ctrl::Observation& f) {
  ctrl::Report rep;
  X_WG_ = f.X_WG;
  if (!f.cloud || f.cloud->Size() == 0) {
    rep.status = "no_points";
    rep.lost = true;
    rep.reason = "the camera saw no object pixel";
    rep.diagnostics.Set("cloud_points", 0);
    rep.diagnostics.Set("matched_points", 0);
  } else {
    std::vector<tracking::GripperPose> gp;
    for (size_t g = 0; g < f.X_WG.size(); ++g) gp.push_back({static_cast<int>(g), f.X_WG[g]});
    const tracking::TrackResult tr = tracker_->Track(*f.cloud, view_.X_WC.translation(), gp, &view_);
    rep.status = tracking::ToString(tr.status);
    rep.lost = tr.status == tracking::TrackStatus::kTrackingLost || tr.status == tracking::TrackStatus::kSolveFailed;
    rep.reason = tr.reason;
    auto& d = rep.diagnostics;
    d.Set("cloud_points", tr.cloud_points);
    d.Set("matched_points", tr.matched_points);
    d.Set("ms_filter", tr.ms.filter);
    d.Set("ms_visibility", tr.ms.visibility);
    d.Set("ms_icp", tr.ms.icp);
    d.Set("ms_correspondences", tr.ms.correspondences);
    d.Set("ms_arap", tr.ms.deformation);
    d.Set("ms_tracking", tr.ms.total);
  }
  rep.diagnostics.Set("target_index", target_index_);
  // Planner snapshots along the initial path (the paper's intermediate targets, §VII-E).
  if (f.phase == "initial")
    while (next_snapshot_ < wanted_.size() && f.phase_time + 1e-9 >= wanted_[next_snapshot_]) {
      snapshots_.push_back(tracker_->LatticeShape());
      ++next_snapshot_;
    }
  rep.estimate = Estimate();
  return rep;
}

void ArapController::OnDesiredShape() {
  s_star_ = tracker_->LatticeShape();
  servoed_ = servo::Without(RegionNodes(*model_, opt_.region), gripped_);
  if (servoed_.empty()) throw std::invalid_argument("servo.region selects no lattice node outside the gripped ones");
}

void ArapController::OnServoStart() {
  while (snapshots_.size() < wanted_.size()) snapshots_.push_back(tracker_->LatticeShape());
  partition_ = servo::MakePartition(*model_, gripped_, servo::Without(servoed_, gripped_));
  if (servo::JacobianHas(opt_.servo.jacobian, servo::kRunnerProvided))
    servo_.emplace(*model_, *partition_, opt_.servo, opt_.jacobian_factory(*model_, *partition_));
  else
    servo_.emplace(*model_, *partition_, opt_.servo);

  std::vector<Points> targets(snapshots_.rbegin(), snapshots_.rend());
  targets.push_back(*s_star_);
  servo::PlannerOptions po;
  po.switch_rmse = opt_.planner_switch_rmse;
  if (opt_.planner == "auto") {
    po.max_step_angle = 0.5;
    po.unwrap_on_stall = true;
  }
  if (opt_.planner != "none") planner_.emplace(*model_, targets, servoed_, po);
  probe_.reset();
  if (!opt_.probe_jacobians.empty())
    probe_ = std::make_unique<JacobianProbe>(opt_.probe_jacobians, *model_, *partition_, opt_.servo);
  target_ = &*s_star_;
  target_index_ = 0;
  at_final_ = !planner_;
  last_stalled_ = false;
}

ctrl::Action ArapController::Act(double time) {
  const auto t0 = std::chrono::steady_clock::now();
  ctrl::Action a;
  bool stalled_before = false;
  if (planner_) {
    const servo::PlannerUpdate u = planner_->Update(tracker_->LatticeShape(), last_stalled_);
    target_ = u.target;
    target_index_ = u.index;
    at_final_ = u.is_final;
    if (u.switched) servo_->Reset();
    stalled_before = last_stalled_ && !u.switched;
  }
  servo::ServoInput in;
  in.s = &tracker_->LatticeShape();
  in.R = &tracker_->NodeRotations();
  in.X_WG = X_WG_;
  in.target = target_;
  in.time = time;
  const servo::ServoResult res = servo_->Step(in);
  auto& d = a.diagnostics;
  d.Label("servo_status", servo::ToString(res.status));
  d.Set("jacobian_sigma_min", res.sigma_min);
  d.Set("ms_jacobian", res.jacobian_ms);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  d.Set("ms_control", std::max(0.0, ms - res.jacobian_ms));  // planner + control law
  // Diagnostics only, after the timed part: a probe's cost is not control cost.
  if (probe_ && res.status != servo::ServoStatus::kNonFinite) {
    const auto& sv = partition_->servoed;
    Eigen::VectorXd e(3 * static_cast<Eigen::Index>(sv.size()));
    for (size_t k = 0; k < sv.size(); ++k) e.segment<3>(3 * static_cast<Eigen::Index>(k)) = in.s->col(sv[k]) - target_->col(sv[k]);
    servo::JacobianInput ji;
    ji.s = in.s;
    ji.R = in.R;
    ji.X_WG = in.X_WG;
    probe_->Evaluate(ji, e, res.twists, &d);
  }
  last_stalled_ = res.status == servo::ServoStatus::kStalled;
  if (res.status == servo::ServoStatus::kNonFinite) throw std::runtime_error("servo: non-finite input");
  const double est = Estimate();
  if (res.status == servo::ServoStatus::kStalled && at_final_ && !planner_) {
    a.done = true;
    a.reason = fmt::format("no progress over {:.3g} s after the gain ramp at lattice RMSE {:.1f} mm",
                           opt_.servo.StallWindow(), est * 1e3);
  } else if (stalled_before && at_final_) {
    a.done = true;
    a.reason = fmt::format("stalled at the final target, lattice RMSE {:.1f} mm", est * 1e3);
  }
  a.twists = res.twists;
  return a;
}

const Points* ArapController::ObjectEstimate() const { return tracker_ ? &tracker_->ObjectShape() : nullptr; }

ctrl::Drawing ArapController::Draw() const {
  ctrl::Drawing dr;
  if (!tracker_) return dr;
  dr.nodes = tracker_->LatticeShape();
  const auto& off = model_->NeighbourOffsets();
  const auto& idx = model_->NeighbourIndices();
  // Each undirected lattice edge once.
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i + 1 < static_cast<int>(off.size()); ++i)
    for (int k = off[i]; k < off[i + 1]; ++k)
      if (idx[k] > i) e.emplace_back(i, idx[k]);
  dr.edges.resize(2, static_cast<Eigen::Index>(e.size()));
  for (size_t k = 0; k < e.size(); ++k) dr.edges.col(static_cast<Eigen::Index>(k)) << e[k].first, e[k].second;
  return dr;
}

}  // namespace sb::arap
