#include "softbench/tracking/tracker.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "softbench/common/check.h"
#include "softbench/common/object_kinds.h"

namespace sb::tracking {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

const TrackerOptions& Validated(const TrackerOptions& o) {
  o.Validate();
  return o;
}

RestNormals MakeNormals(const lattice::LatticeModel& m, const TrackerOptions& o, const RestNormals* given) {
  if (given == nullptr) return EstimateRestNormals(m.RestPoints(), o.normals_k, o.normals_probe_radius);
  if (given->n_u.cols() != m.NumPoints() || given->n_u.rows() != 3)
    InvalidArgument("rest_normals.n_u.cols", given->n_u.cols(), "must equal the rest point count " + std::to_string(m.NumPoints()));
  RestNormals r = *given;
  if (r.two_sided.empty()) r.two_sided.assign(m.NumPoints(), 0);
  if (static_cast<int>(r.two_sided.size()) != m.NumPoints())
    InvalidArgument("rest_normals.two_sided.size", r.two_sided.size(), "must be empty or the rest point count");
  for (int j = 0; j < m.NumPoints(); ++j) {
    const double len = r.n_u.col(j).norm();
    if (!(len > 1e-12) || !std::isfinite(len))
      InvalidArgument("rest_normals.n_u[" + std::to_string(j) + "] norm", len, "must be finite and > 0");
    r.n_u.col(j) /= len;
  }
  return r;
}

}  // namespace

void RecoveryOptions::Validate(const std::string& prefix) const {
  icp.Validate(prefix + ".icp");
  if (!(crop_margin >= 0) || !std::isfinite(crop_margin))
    InvalidArgument(prefix + ".crop_margin", crop_margin, "must be finite and >= 0 [m]");
  if (!(fit_margin >= 0) || !std::isfinite(fit_margin))
    InvalidArgument(prefix + ".fit_margin", fit_margin, "must be finite and >= 0 [m]");
  if (max_passes < 1) InvalidArgument(prefix + ".max_passes", max_passes, "must be >= 1");
  if (!(settle_motion >= 0) || !std::isfinite(settle_motion))
    InvalidArgument(prefix + ".settle_motion", settle_motion, "must be finite and >= 0 [m]");
  if (max_frames < 1) InvalidArgument(prefix + ".max_frames", max_frames, "must be >= 1");
  if (min_frames < 1 || min_frames > max_frames)
    InvalidArgument(prefix + ".min_frames", min_frames, "must be in [1, max_frames]");
  if (!(min_motion >= 0) || !std::isfinite(min_motion))
    InvalidArgument(prefix + ".min_motion", min_motion, "must be finite and >= 0 [m]");
}

void TrackerOptions::Validate(const std::string& prefix) const {
  filter.Validate(prefix + ".filter");
  recovery.Validate(prefix + ".recovery");
  icp.Validate(prefix + ".icp");
  correspondences.Validate(prefix + ".correspondences");
  fit.Validate(prefix + ".fit");
  if (!(gripper_exclusion_radius >= 0) || !std::isfinite(gripper_exclusion_radius))
    InvalidArgument(prefix + ".gripper_exclusion_radius", gripper_exclusion_radius, "must be finite and >= 0 [m]");
  if (min_cloud_points < 1) InvalidArgument(prefix + ".min_cloud_points", min_cloud_points, "must be >= 1");
  if (correspondence_rounds < 1) InvalidArgument(prefix + ".correspondence_rounds", correspondence_rounds, "must be >= 1");
  if (min_matched_points < 1) InvalidArgument(prefix + ".min_matched_points", min_matched_points, "must be >= 1");
  if (normals_k < 3) InvalidArgument(prefix + ".normals_k", normals_k, "must be >= 3");
  if (!(normals_probe_radius > 0) || !std::isfinite(normals_probe_radius))
    InvalidArgument(prefix + ".normals_probe_radius", normals_probe_radius, "must be finite and > 0 [m]");
}

const char* ToString(TrackStatus s) {
  switch (s) {
    case TrackStatus::kOk: return "ok";
    case TrackStatus::kNotConverged: return "not_converged";
    case TrackStatus::kTrackingLost: return "tracking_lost";
    case TrackStatus::kSolveFailed: return "solve_failed";
  }
  return "unknown";
}

std::string TrackResult::Report() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%s%s%s: %d cloud pts, %d/%d visible matched (%.0f%%), icp %d it %.2f mm, ff %d it (%.1e m), "
                "%.3f ms [filter %.3f vis %.3f icp %.3f corr %.3f def %.3f]",
                ToString(status), reason.empty() ? "" : " (", reason.empty() ? "" : (reason + ")").c_str(), cloud_points,
                matched_points, visible_points, 100.0 * matched_fraction, icp_iterations, 1e3 * icp_rmse,
                flipflop_iterations, flipflop_change, ms.total, ms.filter, ms.visibility, ms.icp, ms.correspondences,
                ms.deformation);
  std::string out = buf;
  if (recovery_passes > 0)
    out += " [recovery " + std::to_string(recovery_passes) + " passes" + (deformation_skipped ? ", rigid only]" : "]");
  return out;
}

Tracker::Tracker(lattice::LatticeModel model, const TrackerOptions& options, const Isometry3& X_WO,
                 const RestNormals* rest_normals)
    : model_(std::move(model)),
      options_(Validated(options)),
      normals_(MakeNormals(model_, options_, rest_normals)),
      normal_transfer_(model_),
      fitter_(model_, options_.fit) {
  if (!X_WO.matrix().allFinite()) InvalidArgument("X_WO", "non-finite", "must be a finite pose");
  Reset(X_WO * model_.RestNodes());
  d_f_.resize(3, 1024);
}

void Tracker::Reset(const Points& s_c) {
  if (s_c.cols() != model_.NumNodes() || !s_c.allFinite())
    InvalidArgument("s_c.cols", s_c.cols(), "must be a finite 3×" + std::to_string(model_.NumNodes()) + " lattice shape");
  s_c_ = s_c;
  recovering_ = false;
  starting_ = true;
  start_frames_ = 0;
  R_.clear();
  lattice::ComputeRotations(model_, s_c_, &R_);
  p_c_ = model_.Embed(s_c_);
}

void Tracker::SetKnownNodes(int gripper_id, const std::vector<int>& nodes, const Isometry3& X_WG) {
  for (size_t k = 0; k < nodes.size(); ++k) {
    const int n = nodes[k];
    if (n < 0 || n >= model_.NumNodes())
      InvalidArgument("known_nodes[" + std::to_string(k) + "]", n, "must be a lattice node index");
    for (const auto& [id, g] : grips_)
      if (id != gripper_id && std::find(g.nodes.begin(), g.nodes.end(), n) != g.nodes.end())
        InvalidArgument("known_nodes[" + std::to_string(k) + "]", n, "already held by gripper " + std::to_string(id));
  }
  if (!X_WG.matrix().allFinite()) InvalidArgument("X_WG", "non-finite", "must be a finite pose");
  Grip g;
  g.nodes = nodes;
  g.p_G.resize(3, nodes.size());
  const Isometry3 X_GW = X_WG.inverse();
  for (size_t k = 0; k < nodes.size(); ++k) g.p_G.col(k) = X_GW * s_c_.col(nodes[k]);
  grips_[gripper_id] = std::move(g);
}

void Tracker::ClearKnownNodes(int gripper_id) { grips_.erase(gripper_id); }

std::vector<int> Tracker::NearestNodes(const Vec3& p_W, int k) const {
  std::vector<int> order(model_.NumNodes());
  for (int i = 0; i < model_.NumNodes(); ++i) order[i] = i;
  k = std::clamp(k, 0, model_.NumNodes());
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) {
    return (s_c_.col(a) - p_W).squaredNorm() < (s_c_.col(b) - p_W).squaredNorm();
  });
  order.resize(k);
  return order;
}

int Tracker::CropAndIndex(const PointCloud& cloud_W, const Points& p, double margin,
                          std::span<const GripperPose> grippers, const CameraView* view) {
  Aabb box = BoundingBox(p);
  box.min.array() -= margin;
  box.max.array() += margin;
  PixelRoi roi;
  const bool use_roi = view != nullptr && cloud_W.IsOrganised() && view->K.width == cloud_W.width &&
                       view->K.height == cloud_W.height;
  if (use_roi) roi = ProjectBox(box, view->X_WC, view->K);
  int nd = filter_.Apply(cloud_W, box, options_.filter.voxel, &d_f_, use_roi ? &roi : nullptr);
  if (options_.gripper_exclusion_radius > 0 && !grippers.empty()) {
    const double r2 = options_.gripper_exclusion_radius * options_.gripper_exclusion_radius;
    int kept = 0;
    for (int a = 0; a < nd; ++a) {
      bool near = false;
      for (const GripperPose& gp : grippers) near = near || (d_f_.col(a) - gp.X_WG.translation()).squaredNorm() < r2;
      if (!near) d_f_.col(kept++) = d_f_.col(a);
    }
    nd = kept;
  }
  // The structures are prepared where a query needs them (ICP: kNearest, correspondences: kMutual).
  if (nd >= options_.min_cloud_points) cloud_tree_.Build(d_f_, nd, 0);
  return nd;
}

int Tracker::GatherVisible(const Points& p, const Vec3& p_WC) {
  const int nv = SelectVisible(p, n_c_, normals_.two_sided, p_WC, &visible_);
  if (p_vis_.cols() < nv) {
    p_vis_.resize(3, model_.NumPoints());
    n_vis_.resize(3, model_.NumPoints());
  }
  for (int a = 0; a < nv; ++a) {
    p_vis_.col(a) = p.col(visible_[a]);
    n_vis_.col(a) = n_c_.col(visible_[a]);
  }
  return nv;
}

void Tracker::ApplyRigid(const Isometry3& X) {
  const Mat3 Rx = X.linear();
  const Vec3 tx = X.translation();
  s_work_ = (Rx * s_work_).colwise() + tx;
  p_work_ = (Rx * p_work_).colwise() + tx;
  for (auto& Ri : R_work_) Ri = Rx * Ri;
  n_c_ = Rx * n_c_;
}

std::string Tracker::RecoverStartOffset(const PointCloud& cloud_W, const Vec3& p_WC, std::span<const GripperPose> grippers,
                                        const CameraView* view, int nk, TrackResult* r, int* nd, bool* skip_deformation) {
  // Start phase (after construction / Reset, until the pose settles): the start shape may
  // be a few cm off, which the normal crop hides (see RecoveryOptions).
  const RecoveryOptions& ro = options_.recovery;
  s_before_ = s_work_;  // member scratch: same size every frame, no allocation
  while (r->recovery_passes < ro.max_passes) {
    ++r->recovery_passes;
    // Wide crop around the current estimate: the far end of the cloud shows the slide.
    if (CropAndIndex(cloud_W, p_work_, ro.crop_margin, grippers, view) < options_.min_cloud_points) break;
    const int nr = GatherVisible(p_work_, p_WC);
    if (nr < options_.min_matched_points) break;
    cloud_tree_.Prepare(NeighbourIndex::kNearest);
    const IcpResult rec = AlignRigid(p_vis_, &n_vis_, nr, d_f_, cloud_tree_, ro.icp, Isometry3::Identity(), &icp_scratch_);
    if (!rec.ok) break;
    s_pass_ = s_work_;
    ApplyRigid(rec.X);
    r->icp_rmse = rec.rmse;
    r->icp_iterations += rec.iterations;
    r->icp_converged = rec.converged;
    // A pass that no longer moves the estimate: the rigid pose has converged.
    if ((s_work_ - s_pass_).colwise().norm().maxCoeff() < ro.min_motion) break;
  }
  // A crop around the recovered estimate for the deformation (a little wider than the
  // normal one: the estimate may still be a few mm off, and a cut-off end would pull it back).
  *nd = CropAndIndex(cloud_W, p_work_, std::max(options_.filter.margin, ro.fit_margin), grippers, view);
  r->cloud_points = *nd;
  if (*nd < options_.min_cloud_points) return std::to_string(*nd) + " cloud points in the recovered crop box";
  // Rigid-only while the pose is still moving (a deformation fitted now would absorb the
  // offset); a frame whose passes moved no node by more than settle_motion ends the phase.
  r->recovery_motion = (s_work_ - s_before_).colwise().norm().maxCoeff();
  // (Never with known nodes: the fit is what holds them at the gripper positions.)
  *skip_deformation = ro.rigid_only && nk == 0 && r->recovery_motion > ro.settle_motion;
  return "";
}

TrackResult Tracker::Track(const PointCloud& cloud_W, const Vec3& p_WC, std::span<const GripperPose> grippers,
                           const CameraView* view) {
  const auto t0 = Clock::now();
  TrackResult r;
  auto lost = [&](TrackStatus st, std::string why) {
    r.status = st;
    r.reason = std::move(why);
    r.ms.total = Ms(t0, Clock::now());
    return r;
  };
  if (!p_WC.allFinite()) InvalidArgument("p_WC", "non-finite", "the camera centre must be finite");
  if (cloud_W.Size() == 0) return lost(TrackStatus::kTrackingLost, "empty cloud");

  // 1. Crop to the previous p^c's box + margin, voxelise.
  // After a recovery frame the estimate may still be a few mm off: a wider crop keeps the
  // cloud's ends, which observe the remaining slide.
  const double margin = recovering_ ? std::max(options_.filter.margin, options_.recovery.fit_margin) : options_.filter.margin;
  int nd = CropAndIndex(cloud_W, p_c_, margin, grippers, view);
  r.cloud_points = nd;
  if (nd < options_.min_cloud_points)
    return lost(TrackStatus::kTrackingLost, std::to_string(nd) + " cloud points in the crop box (all NaN or out of view?)");
  const auto t1 = Clock::now();
  r.ms.filter = Ms(t0, t1);

  // 2. Visible points from the normals of p^c.
  normal_transfer_.Apply(s_c_, normals_.n_u, &n_c_);
  int nv = GatherVisible(p_c_, p_WC);
  if (nv < options_.min_matched_points)
    return lost(TrackStatus::kTrackingLost, std::to_string(nv) + " visible object points");
  const auto t2 = Clock::now();
  r.ms.visibility = Ms(t1, t2);

  s_work_ = s_c_;
  R_work_ = R_;
  p_work_ = p_c_;
  // Known nodes of the grippers present in this frame.
  known_nodes_.clear();
  int nk = 0;
  for (const GripperPose& gp : grippers) {
    const auto it = grips_.find(gp.id);
    if (it != grips_.end()) nk += static_cast<int>(it->second.nodes.size());
  }
  known_pos_.resize(3, nk);
  nk = 0;
  for (const GripperPose& gp : grippers) {
    const auto it = grips_.find(gp.id);
    if (it == grips_.end()) continue;
    if (!gp.X_WG.matrix().allFinite()) InvalidArgument("grippers[id=" + std::to_string(gp.id) + "].X_WG", "non-finite", "must be finite");
    for (size_t k = 0; k < it->second.nodes.size(); ++k) {
      known_nodes_.push_back(it->second.nodes[k]);
      known_pos_.col(nk++) = gp.X_WG * it->second.p_G.col(k);
    }
  }
  fitter_.SetKnownNodes(known_nodes_);

  // Known nodes first pre-align the shape rigidly (Kabsch on the held nodes): the grippers
  // pin the DOFs that the surface leaves unobservable (a rope's slide along its axis).
  if (nk >= 3) {
    const Points src = s_work_(Eigen::all, known_nodes_);
    const Eigen::Matrix4d T = Eigen::umeyama(src, known_pos_, false);
    if (T.allFinite()) {
      const Mat3 Rk = T.block<3, 3>(0, 0);
      const Vec3 tk = T.block<3, 1>(0, 3);
      s_work_ = (Rk * s_work_).colwise() + tk;
      p_work_ = (Rk * p_work_).colwise() + tk;
      n_vis_.leftCols(nv) = Rk * n_vis_.leftCols(nv);
      p_vis_.leftCols(nv) = (Rk * p_vis_.leftCols(nv)).colwise() + tk;
      n_c_ = Rk * n_c_;
      for (auto& Ri : R_work_) Ri = Rk * Ri;
    }
  }

  bool skip_deformation = false;
  // 3. Rigid ICP of p_v to d_f, applied to s^c, p^c (and the rotations' warm start).
  if (options_.run_icp && (options_.icp_with_known_nodes || nk < 3)) {
    cloud_tree_.Prepare(NeighbourIndex::kNearest);
    const IcpResult icp = AlignRigid(p_vis_, &n_vis_, nv, d_f_, cloud_tree_, options_.icp, Isometry3::Identity(), &icp_scratch_);
    r.icp_iterations = icp.iterations;
    r.icp_rmse = icp.rmse;
    r.icp_uncovered = icp.uncovered;
    r.icp_converged = icp.converged;
    if (!icp.ok) return lost(TrackStatus::kTrackingLost, "ICP found " + std::to_string(icp.pairs) + " pairs");
    ApplyRigid(icp.X);
    // Not with >= 3 known nodes (icp_with_known_nodes): the grippers already fix the pose.
    if (options_.recovery.enabled && starting_ && nk < 3) {
      std::string why = RecoverStartOffset(cloud_W, p_WC, grippers, view, nk, &r, &nd, &skip_deformation);
      if (!why.empty()) return lost(TrackStatus::kTrackingLost, std::move(why));
    }
    // Visible set after the registration (§IV-B, last paragraph): re-test the rotated normals.
    nv = SelectVisible(p_work_, n_c_, normals_.two_sided, p_WC, &visible_);
  }
  r.ms.icp = Ms(t2, Clock::now());
  r.visible_points = nv;
  bool converged = !skip_deformation;
  r.deformation_skipped = skip_deformation;

  for (int round = 0; round < (skip_deformation ? 0 : options_.correspondence_rounds); ++round) {
    // 4. Correspondences.
    const auto t3 = Clock::now();
    if (round > 0) model_.Embed(s_work_, &p_work_);
    cloud_tree_.Prepare(NeighbourIndex::kMutual);
    const int na = FindCorrespondences(p_work_, visible_, d_f_, nd, cloud_tree_, options_.correspondences, &matched_,
                                       &targets_, &corr_scratch_);
    r.matched_points = na;
    r.matched_fraction = nv > 0 ? static_cast<double>(na) / nv : 0.0;
    const auto t4 = Clock::now();
    r.ms.correspondences += Ms(t3, t4);
    if (na < options_.min_matched_points)
      return lost(TrackStatus::kTrackingLost, std::to_string(na) + " matched points");

    // 5. Deformation.
    const LatticeFitResult fit = fitter_.Fit(matched_, targets_, known_pos_, &s_work_, &R_work_);
    r.flipflop_iterations += fit.iterations;
    r.flipflop_change = fit.last_change;
    r.ms.deformation += Ms(t4, Clock::now());
    if (fit.status == FitStatus::kSolveFailed || !s_work_.allFinite())
      return lost(TrackStatus::kSolveFailed, "sparse factorisation/solve failed");
    converged = fit.status == FitStatus::kConverged;
  }

  s_c_ = s_work_;
  R_ = R_work_;
  recovering_ = r.recovery_passes > 0;
  // The start phase ends when the wide-crop passes no longer move the pose, after
  // recovery.max_frames frames, or on a frame the grippers pre-align (no ICP): the
  // grippers' known nodes then pin the pose.
  if (starting_) {
    const RecoveryOptions& ro = options_.recovery;
    ++start_frames_;
    if (r.recovery_passes == 0 || start_frames_ >= ro.max_frames ||
        (start_frames_ >= ro.min_frames && r.recovery_motion <= ro.settle_motion))
      starting_ = false;
  }
  model_.Embed(s_c_, &p_c_);
  r.status = converged ? TrackStatus::kOk : TrackStatus::kNotConverged;
  r.ms.total = Ms(t0, Clock::now());
  return r;
}

namespace {
// Each override and the option it sets, paired once: f(override, option). icp_metric (a name
// for an enum) is handled by the callers.
template <class V, class O, class F>
void EachOption(V& v, O& o, F f) {
  f(v.correspondence_rounds, o.correspondence_rounds);
  f(v.crop_margin, o.filter.margin);
  f(v.icp_with_known_nodes, o.icp_with_known_nodes);
  f(v.gamma_matched, o.fit.gamma_matched);
  f(v.gamma_other, o.fit.gamma_other);
  f(v.data_weight, o.fit.data_weight);
  f(v.fit_max_iterations, o.fit.max_iterations);
  f(v.fit_tolerance, o.fit.tolerance);
  f(v.fit_energy_tolerance, o.fit.energy_tolerance);
  f(v.fit_anderson_depth, o.fit.anderson_depth);
  f(v.icp_point_weight, o.icp.point_weight);
  f(v.icp_max_iterations, o.icp.max_iterations);
  f(v.icp_tolerance, o.icp.tolerance);
  f(v.two_way, o.correspondences.two_way);
  f(v.match_distance, o.correspondences.max_distance);
  f(v.recovery, o.recovery.enabled);
  f(v.recovery_max_frames, o.recovery.max_frames);
  f(v.recovery_min_frames, o.recovery.min_frames);
  f(v.recovery_max_passes, o.recovery.max_passes);
  f(v.recovery_icp_iterations, o.recovery.icp.max_iterations);
  f(v.recovery_icp_point_weight, o.recovery.icp.point_weight);
  f(v.recovery_rigid_only, o.recovery.rigid_only);
  f(v.recovery_crop_margin, o.recovery.crop_margin);
  f(v.recovery_fit_margin, o.recovery.fit_margin);
  f(v.recovery_min_motion, o.recovery.min_motion);
  f(v.recovery_settle_motion, o.recovery.settle_motion);
}
}  // namespace

void TrackerOverrides::ApplyTo(TrackerOptions* o) const {
  EachOption(*this, *o, [](const auto& from, auto& to) {
    if (from) to = *from;
  });
  if (icp_metric) {
    if (*icp_metric == "point_to_plane") o->icp.metric = IcpMetric::kPointToPlane;
    else if (*icp_metric == "point_to_point") o->icp.metric = IcpMetric::kPointToPoint;
    else InvalidArgument("tracking.icp.metric", *icp_metric, "must be point_to_plane or point_to_point");
  }
}

TrackerOverrides TrackerOverrides::From(const TrackerOptions& o) {
  TrackerOverrides v;
  EachOption(v, o, [](auto& field, const auto& value) { field = value; });
  v.icp_metric = o.icp.metric == IcpMetric::kPointToPoint ? "point_to_point" : "point_to_plane";
  return v;
}

TrackerOptions TrackerOptionsFor(const std::string& object_kind, const std::string& weights, int linear_rounds,
                                 const TrackerOverrides& overrides) {
  TrackerOptions to;
  const bool linear = IsLinearObjectKind(object_kind);  // rope, string (softbench/common/object_kinds.h)
  if (linear) to.correspondence_rounds = linear_rounds;
  if (weights == "linear" || (weights == "auto" && linear)) to.fit = LinearObjectFit();
  else if (weights == "camera") to.fit = LatticeFitOptions::CameraTuned();
  overrides.ApplyTo(&to);
  return to;
}

}  // namespace sb::tracking
