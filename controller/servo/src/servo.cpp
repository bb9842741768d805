#include "softbench/servo/servo.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "softbench/common/check.h"

namespace sb::servo {

const char* ToString(ServoStatus s) {
  switch (s) {
    case ServoStatus::kOk: return "ok";
    case ServoStatus::kConverged: return "converged";
    case ServoStatus::kStalled: return "stalled";
    case ServoStatus::kSingular: return "singular";
    case ServoStatus::kNonFinite: return "non_finite";
  }
  return "unknown";
}

void ServoOptions::Validate(const std::string& prefix) const {
  control.Validate(prefix + ".control");
  jacobian_options.exact.Validate(prefix + ".jacobian.exact");
  jacobian_options.numeric.Validate(prefix + ".jacobian.numeric");
  jacobian_options.diminishing_rigidity.Validate(prefix + ".jacobian.diminishing_rigidity");
  if (!(converged_rmse >= 0.0) || !std::isfinite(converged_rmse))
    InvalidArgument(prefix + ".converged_rmse", converged_rmse, "must be finite and >= 0");
  if (!(stall_window > 0.0) || !std::isfinite(stall_window))
    InvalidArgument(prefix + ".stall_window", stall_window, "must be finite and > 0");
  if (!(stall_time_constants >= 0.0) || !std::isfinite(stall_time_constants))
    InvalidArgument(prefix + ".stall_time_constants", stall_time_constants, "must be finite and >= 0");
  if (!(stall_min_progress >= 0.0 && stall_min_progress < 1.0))
    InvalidArgument(prefix + ".stall_min_progress", stall_min_progress, "must be in [0, 1)");
  if (jacobian_every < 1) InvalidArgument(prefix + ".jacobian_every", jacobian_every, "must be >= 1");
}

double ServoOptions::StallWindow() const {
  const double k = control.gain_rotation > 0.0 ? std::min(control.gain, control.gain_rotation) : control.gain;
  return std::max(stall_window, stall_time_constants / k);
}

double LatticeRmse(const Points& s, const Points& t, const std::vector<int>& nodes) {
  if (nodes.empty()) return 0.0;
  double sum = 0.0;
  for (int n : nodes) sum += (s.col(n) - t.col(n)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(nodes.size()));
}

std::string ServoResult::Report() const {
  double vmax = 0.0;
  for (const auto& t : twists) vmax = std::max(vmax, t.v.norm());
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s: rmse %.1f mm, jac %s %.2f ms, sigma %.2e, |v|max %.3f m/s%s", ToString(status),
                rmse * 1e3, ToString(jacobian_status), jacobian_ms, sigma_min, vmax, saturated ? " (saturated)" : "");
  return buf;
}

ShapeServo::ShapeServo(const lattice::LatticeModel& model, NodePartition partition, ServoOptions options)
    : model_(&model), p_(std::move(partition)), opt_(std::move(options)) {
  opt_.Validate();
  JacobianOptions jo = opt_.jacobian_options;
  jo.exact.compute_jsg = false;  // the control law needs J_sp only
  jac_ = MakeJacobian(opt_.jacobian, model, p_, jo);
}

ShapeServo::ShapeServo(const lattice::LatticeModel& model, NodePartition partition, ServoOptions options,
                       std::unique_ptr<JacobianProvider> jacobian)
    : model_(&model), p_(std::move(partition)), opt_(std::move(options)), jac_(std::move(jacobian)) {
  opt_.Validate();
  if (!jac_) InvalidArgument("servo.jacobian", "null", "must be a provider");
}

void ShapeServo::Reset() {
  started_ = false;
  history_.clear();
  steps_ = 0;
  last_J_ = JacobianResult{};
}

ServoResult ShapeServo::Step(const ServoInput& in) {
  const int nl = model_->NumNodes();
  if (in.s == nullptr || in.s->cols() != nl)
    InvalidArgument("servo.input.s.cols", in.s ? in.s->cols() : -1, "must equal the node count " + std::to_string(nl));
  if (in.target == nullptr || in.target->cols() != nl)
    InvalidArgument("servo.input.target.cols", in.target ? in.target->cols() : -1,
                    "must equal the node count " + std::to_string(nl));
  if (static_cast<int>(in.X_WG.size()) != p_.NumGrippers())
    InvalidArgument("servo.input.X_WG.size", in.X_WG.size(), "must equal the gripper count " + std::to_string(p_.NumGrippers()));
  ServoResult res;
  res.twists.assign(p_.NumGrippers(), Twist{});
  bool poses_ok = true;
  for (const auto& X : in.X_WG) poses_ok = poses_ok && X.matrix().allFinite();
  if (!in.s->allFinite() || !in.target->allFinite() || !poses_ok || !std::isfinite(in.time)) {
    res.status = ServoStatus::kNonFinite;
    res.rmse = std::numeric_limits<double>::quiet_NaN();
    return res;
  }
  if (!started_) {
    started_ = true;
    t0_ = in.time;
  }
  const int ns = static_cast<int>(p_.servoed.size());
  Eigen::VectorXd e(3 * ns);
  for (int a = 0; a < ns; ++a) e.segment<3>(3 * a) = in.s->col(p_.servoed[a]) - in.target->col(p_.servoed[a]);
  res.rmse = LatticeRmse(*in.s, *in.target, p_.servoed);

  JacobianInput ji;
  ji.s = in.s;
  ji.R = in.R;
  ji.X_WG = in.X_WG;
  // A singular or non-finite Jacobian is retried on the next frame; a kNotConverged one (its
  // matrix is filled: an iteration cap or, for the bench's "sim", a settle that did not meet its
  // tolerance) is used like an ok one until the next scheduled update — retrying it every frame
  // made "sim" episodes on slowly settling objects run for hours.
  const bool retry = last_J_.status == JacobianStatus::kSingular || last_J_.status == JacobianStatus::kNonFinite;
  const bool recompute = steps_++ % opt_.jacobian_every == 0 || last_J_.J_sp.size() == 0 || retry;
  if (recompute) last_J_ = jac_->Compute(ji);
  const JacobianResult& J = last_J_;
  res.jacobian_status = J.status;
  res.jacobian_ms = recompute ? J.cost_ms : 0.0;
  bool singular = J.status == JacobianStatus::kSingular || J.status == JacobianStatus::kNonFinite;
  if (J.status != JacobianStatus::kNonFinite) {
    const ControlCommand cmd = ComputeCommand(J.J_sp, e, in.time - t0_, opt_.control);
    res.twists = cmd.twists;
    res.sigma_min = cmd.sigma_min;
    res.saturated = cmd.saturated;
    singular = singular || cmd.singular;
  }

  // The stall window opens at the end of the gain ramp (see ServoOptions::stall_window).
  const double window = opt_.StallWindow();
  bool stalled = false;
  if (in.time - t0_ >= opt_.control.ramp_time) {
    history_.emplace_back(in.time, res.rmse);
    while (history_.size() > 2 && history_[1].first <= in.time - window) history_.pop_front();
    const bool window_full = in.time - history_.front().first >= window;
    stalled = window_full && res.rmse > (1.0 - opt_.stall_min_progress) * history_.front().second;
  }

  if (res.rmse < opt_.converged_rmse) res.status = ServoStatus::kConverged;
  else if (singular) res.status = ServoStatus::kSingular;
  else if (stalled) res.status = ServoStatus::kStalled;
  return res;
}

}  // namespace sb::servo
