#include "softbench/baselines/adaptive.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "softbench/baselines/feature_jacobian.h"
#include "softbench/baselines/feature_sampling.h"
#include "softbench/baselines/twist_tools.h"
#include "softbench/common/check.h"

namespace sb::ctrl {

namespace {

using O = AdaptiveOptions;
const std::vector<NumberField<O>>& Fields() {
  static const std::vector<NumberField<O>> f = {
      {"gain", &O::gain, "gain on the feature error [1/s]", 1e-6, 100},
      {"ramp", &O::ramp, "the gain ramps up linearly over this time [s]", 0, 60},
      {"damping", &O::damping, "damped least-squares lambda [1 on translation, m on rotation columns]", 0, 10},
      {"broyden_rate", &O::broyden_rate, "Broyden update step alpha (0: keep the initial Jacobian) [-]", 0, 1},
      {"max_linear_speed", &O::max_linear_speed, "per-gripper linear speed cap [m/s]", 1e-6, 10},
      {"max_angular_speed", &O::max_angular_speed, "per-gripper angular speed cap [rad/s]", 1e-6, 100},
      {"rigidity", &O::rigidity, "diminishing-rigidity decay of the initial Jacobian [1/m]", 0, 1e4},
      {"explore_distance", &O::explore_distance, "init explore: translation pulse per component [m]", 1e-5, 0.5},
      {"explore_angle", &O::explore_angle, "init explore: rotation pulse per component [rad]", 1e-5, 1.5},
      {"min_step", &O::min_step, "gripper motion between Broyden updates [m, rad]", 0, 1},
      {"stall_window", &O::stall_window, "stop when the feature RMSE did not fall over this window [s]", 0.1, 600},
      {"stall_progress", &O::stall_progress, "... by at least this fraction [-]", 0, 1},
  };
  return f;
}
const std::vector<std::string> kInits = {"rigidity", "explore"};
constexpr int kMaxFeatures = 10000;
constexpr double kHoldTime = 1.0;  // below the threshold this long: done [s]

OptionInfo FeaturesInfo(const AdaptiveOptions& d) {
  return {"features", std::to_string(d.features), "feature points K (farthest-point sampled region points) [-]", 1,
          kMaxFeatures};
}
OptionInfo InitInfo(const AdaptiveOptions& d) {
  return {"init", d.init, "initial Jacobian: rigidity | explore", 0, -1};
}

std::string Mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f mm", 1e3 * m);
  return buf;
}

}  // namespace

std::vector<OptionInfo> AdaptiveOptionInfo() {
  const AdaptiveOptions d;
  std::vector<OptionInfo> out = ListNumbers(Fields(), d);
  out.push_back(FeaturesInfo(d));
  out.push_back(InitInfo(d));
  return out;
}

AdaptiveOptions ParseAdaptiveOptions(const std::map<std::string, std::string>& kv) {
  AdaptiveOptions o;
  const OptionReader r(kv, AdaptiveOptionInfo());
  ReadNumbers(r, Fields(), &o);
  r.Integer("features", &o.features);
  r.Choice("init", kInits, &o.init);
  return o;
}

AdaptiveController::AdaptiveController(const AdaptiveOptions& options, std::unique_ptr<PointTracker> points)
    : opt_(options), points_(points ? std::move(points) : MakeArapPointTracker()) {
  CheckNumbers(Fields(), opt_);
  CheckOptionRange(FeaturesInfo(opt_), opt_.features, std::to_string(opt_.features));
  if (std::find(kInits.begin(), kInits.end(), opt_.init) == kInits.end())
    InvalidArgument("controller.options.init", opt_.init, "must be one of rigidity | explore");
}

void AdaptiveController::Begin(const EpisodeInfo& info) {
  if (info.allowed.size() != 6) throw std::invalid_argument("adaptive: EpisodeInfo::allowed must have 6 entries");
  if (info.num_grippers < 1) throw std::invalid_argument("adaptive: no gripper");
  if (info.rest_cloud.cols() == 0) throw std::invalid_argument("adaptive: empty rest_cloud");
  info_ = info;
  feature_idx_ = FarthestPointSample(info.rest_cloud, info.region, opt_.features);
  features_rest_.resize(3, static_cast<Eigen::Index>(feature_idx_.size()));
  for (size_t k = 0; k < feature_idx_.size(); ++k) features_rest_.col(k) = info.rest_cloud.col(feature_idx_[k]);
  points_->Begin(info);
  grasp_ = {};
  have_target_ = servo_ = false;
  X_WG_.clear();
  J_.resize(0, 0);
  broyden_updates_ = 0;
  explore_.clear();
  explore_index_ = 0;
}

void AdaptiveController::OnGrasp(const Grasp& grasp) {
  grasp_ = grasp;
  X_WG_ = grasp.X_WG;
  points_->OnGrasp(grasp);
}

Points AdaptiveController::Features() const {
  const Points& p = points_->Estimate();
  SB_CHECK(p.cols() == info_.rest_cloud.cols());
  Points F(3, static_cast<Eigen::Index>(feature_idx_.size()));
  for (size_t k = 0; k < feature_idx_.size(); ++k) F.col(k) = p.col(feature_idx_[k]);
  return F;
}

double AdaptiveController::FeatureRmse() const {
  return std::sqrt((Features() - s_star_).colwise().squaredNorm().mean());
}

Eigen::VectorXd AdaptiveController::PoseStep(const std::vector<Isometry3>& from) const {
  SB_CHECK(from.size() == X_WG_.size());
  Eigen::VectorXd dq(6 * static_cast<Eigen::Index>(from.size()));
  for (size_t g = 0; g < from.size(); ++g) dq.segment<6>(6 * g) = PoseDelta(from[g], X_WG_[g]);
  return dq;
}

Report AdaptiveController::Observe(const Observation& frame) {
  if (static_cast<int>(frame.X_WG.size()) != info_.num_grippers)
    throw std::invalid_argument("adaptive: observation with " + std::to_string(frame.X_WG.size()) + " gripper poses");
  X_WG_ = frame.X_WG;
  Report r;
  const bool ok = points_->Update(frame, &r.reason);
  if (!ok) {
    r.lost = true;
    r.status = "lost";
  }
  if (have_target_) {
    r.estimate = FeatureRmse();
    r.diagnostics.Set("feature_rmse_m", r.estimate);
  }
  if (servo_ && Exploring()) r.status = ok ? "explore" : r.status;
  if (servo_ && ok && !Exploring() && opt_.broyden_rate > 0) {
    const Eigen::VectorXd dq = PoseStep(anchor_X_);
    if (dq.norm() >= opt_.min_step) {
      const Points F = Features();
      const Points dS = F - anchor_s_;
      const Eigen::VectorXd ds = Eigen::Map<const Eigen::VectorXd>(dS.data(), dS.size());
      if (BroydenUpdate(&J_, ds, dq, opt_.broyden_rate, opt_.min_step)) ++broyden_updates_;
      anchor_s_ = F;
      anchor_X_ = X_WG_;
    }
  }
  if (servo_) r.diagnostics.Set("broyden_updates", broyden_updates_);
  return r;
}

void AdaptiveController::OnDesiredShape() {
  s_star_ = Features();
  have_target_ = true;
}

void AdaptiveController::OnServoStart() {
  if (!have_target_) throw std::logic_error("adaptive: OnServoStart before OnDesiredShape");
  if (static_cast<int>(X_WG_.size()) != info_.num_grippers)
    throw std::logic_error("adaptive: no gripper poses observed");
  const int G = info_.num_grippers;
  std::vector<Points> held(G);
  std::vector<Vec3> origins(G);
  for (int g = 0; g < G; ++g) {
    origins[g] = X_WG_[g].translation();
    const bool have_held = static_cast<int>(grasp_.held.size()) == G && !grasp_.held[g].empty();
    if (have_held) {
      held[g].resize(3, static_cast<Eigen::Index>(grasp_.held[g].size()));
      for (size_t k = 0; k < grasp_.held[g].size(); ++k) {
        const int i = grasp_.held[g][k];
        if (i < 0 || i >= info_.rest_cloud.cols()) throw std::invalid_argument("adaptive: held index out of range");
        held[g].col(k) = info_.rest_cloud.col(i);
      }
    } else {
      // No held points: the gripper origin at the grasp, where the object was at rest.
      if (static_cast<int>(grasp_.X_WG.size()) != G)
        throw std::invalid_argument("adaptive: the grasp gives neither held points nor poses of every gripper");
      held[g] = grasp_.X_WG[g].translation();
    }
  }
  J_ = DiminishingRigidityJacobian(Features(), features_rest_, held, origins, opt_.rigidity);
  servo_ = true;
  anchor_s_ = Features();
  anchor_X_ = X_WG_;
  explore_.clear();
  if (opt_.init == "explore")
    for (int g = 0; g < G; ++g)
      for (int c = 0; c < 6; ++c)
        if (info_.allowed[c]) explore_.push_back({g, c});
  explore_index_ = 0;
  explore_frame_ = 0;
  control_start_ = -1;
  below_since_ = -1;
  history_.clear();
}

std::vector<Twist> AdaptiveController::Explore() {
  std::vector<Twist> tw(info_.num_grippers);
  while (Exploring()) {
    const Pulse p = explore_[explore_index_];
    const bool rot = p.component >= 3;
    const double amplitude = rot ? opt_.explore_angle : opt_.explore_distance;
    const double speed_cap = 0.5 * (rot ? opt_.max_angular_speed : opt_.max_linear_speed);
    const int legs = std::max(1, static_cast<int>(std::ceil(amplitude / (speed_cap * info_.dt) - 1e-9)));
    if (explore_frame_ == 0 || explore_frame_ == legs || explore_frame_ == 2 * legs) {
      if (explore_frame_ > 0) {
        // The secant over the leg just done: rate 1 sets the column out, 0.5 averages it back.
        const Points F = Features();
        const Points dS = F - pulse_s_;
        const Eigen::VectorXd ds = Eigen::Map<const Eigen::VectorXd>(dS.data(), dS.size());
        if (BroydenUpdate(&J_, ds, PoseStep(pulse_X_), explore_frame_ == legs ? 1.0 : 0.5, 0.0)) ++broyden_updates_;
      }
      pulse_s_ = Features();
      pulse_X_ = X_WG_;
      if (explore_frame_ == 2 * legs) {
        ++explore_index_;
        explore_frame_ = 0;
        continue;
      }
    }
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    x(p.component) = (explore_frame_ < legs ? 1.0 : -1.0) * amplitude / (legs * info_.dt);
    tw[p.gripper] = Twist::FromVector(x);
    ++explore_frame_;
    return tw;
  }
  // Exploration over: Broyden starts from here.
  anchor_s_ = Features();
  anchor_X_ = X_WG_;
  return tw;
}

std::optional<std::string> AdaptiveController::StopReason(double t, double rmse) {
  if (rmse < info_.threshold) {
    if (below_since_ < 0) below_since_ = t;
    if (t - below_since_ >= kHoldTime - 1e-9)
      return "feature RMSE " + Mm(rmse) + " below the threshold " + Mm(info_.threshold) + " for 1 s";
  } else {
    below_since_ = -1;
  }
  history_.emplace_back(t, rmse);
  const double t0 = t - opt_.stall_window;
  while (history_.size() > 1 && history_[1].first <= t0 + 1e-9) history_.erase(history_.begin());
  if (t - control_start_ >= opt_.ramp + opt_.stall_window - 1e-9 && history_.front().first <= t0 + 1e-9) {
    const double before = history_.front().second;
    if (before - rmse < opt_.stall_progress * before)
      return "stalled: feature RMSE " + Mm(before) + " -> " + Mm(rmse) + " over the last " +
             FormatOptionNumber(opt_.stall_window) + " s";
  }
  return std::nullopt;
}

Action AdaptiveController::Act(double time) {
  if (!servo_) throw std::logic_error("adaptive: Act before OnServoStart");
  Action a;
  if (Exploring()) {
    a.twists = Explore();
    if (Exploring()) {
      a.diagnostics.Label("adaptive_phase", "explore");
      return a;
    }
  }
  if (control_start_ < 0) control_start_ = time;
  a.diagnostics.Label("adaptive_phase", "servo");
  const int G = info_.num_grippers;
  a.twists.assign(G, Twist{});
  const double rmse = FeatureRmse();
  if (auto reason = StopReason(time, rmse)) {
    a.done = true;
    a.reason = *reason;
    return a;
  }
  const Points E = Features() - s_star_;
  const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(E.data(), E.size());
  double sigma_min = 0;
  Eigen::VectorXd q = DampedStep(J_, e, info_.allowed, opt_.damping, &sigma_min);
  q *= opt_.gain * GainRamp(time - control_start_, opt_.ramp);
  // One scale for the whole command: the least-squares direction is what reduces e.
  double scale = 1.0;
  for (int g = 0; g < G; ++g) {
    const double v = q.segment<3>(6 * g).norm(), w = q.segment<3>(6 * g + 3).norm();
    if (v > opt_.max_linear_speed) scale = std::min(scale, opt_.max_linear_speed / v);
    if (w > opt_.max_angular_speed) scale = std::min(scale, opt_.max_angular_speed / w);
  }
  for (int g = 0; g < G; ++g) a.twists[g] = Twist::FromVector(scale * q.segment<6>(6 * g));
  a.diagnostics.Set("jacobian_sigma_min", sigma_min);
  return a;
}

Drawing AdaptiveController::Draw() const {
  Drawing d;
  if (feature_idx_.empty()) return d;
  d.nodes = Features();
  d.edges.resize(2, 0);
  return d;
}

std::unique_ptr<Controller> MakeAdaptive(const AdaptiveOptions& options) {
  return std::make_unique<AdaptiveController>(options);
}

}  // namespace sb::ctrl
