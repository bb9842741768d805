#include "softbench/servo/planner.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <cmath>

#include "softbench/common/check.h"
#include "softbench/servo/servo.h"

namespace sb::servo {

namespace {

// Solves L s = b with node 0 pinned at the origin (L is singular up to translations).
Points Poisson(const lattice::LatticeModel& model, const lattice::Rotations& R) {
  Points b;
  lattice::ArapRhs(model, R, &b);
  const int nl = model.NumNodes();
  const Eigen::SparseMatrix<double>& L = model.Laplacian();
  const Eigen::SparseMatrix<double> Lff = L.bottomRightCorner(nl - 1, nl - 1);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Lff);
  Points s = Points::Zero(3, nl);
  if (ldlt.info() != Eigen::Success) return s;
  const Eigen::MatrixXd x = ldlt.solve(b.rightCols(nl - 1).transpose());
  s.rightCols(nl - 1) = x.transpose();
  return s;
}

}  // namespace

Points ArapInterpolate(const lattice::LatticeModel& model, const Points& from, const Points& to, double alpha) {
  const int nl = model.NumNodes();
  if (from.cols() != nl) InvalidArgument("planner.from.cols", from.cols(), "must equal the node count");
  if (to.cols() != nl) InvalidArgument("planner.to.cols", to.cols(), "must equal the node count");
  if (!(alpha >= 0.0 && alpha <= 1.0)) InvalidArgument("planner.alpha", alpha, "must be in [0, 1]");
  if (alpha == 0.0) return from;
  if (alpha == 1.0) return to;
  lattice::Rotations Ra, Rb, Rt(nl);
  lattice::ComputeRotations(model, from, &Ra);
  lattice::ComputeRotations(model, to, &Rb);
  for (int i = 0; i < nl; ++i) {
    const Eigen::AngleAxisd d(Mat3(Ra[i].transpose() * Rb[i]));
    Rt[i] = Ra[i] * Eigen::AngleAxisd(alpha * d.angle(), d.axis()).toRotationMatrix();
  }
  const Points Pa = Poisson(model, Ra), Pb = Poisson(model, Rb), Pt = Poisson(model, Rt);
  return Pt + (1.0 - alpha) * (from - Pa) + alpha * (to - Pb);
}

Points UnwrapTarget(const lattice::LatticeModel& model, const Points& current) {
  const Points& su = model.RestNodes();
  if (current.cols() != su.cols()) InvalidArgument("planner.current.cols", current.cols(), "must equal the node count");
  const Eigen::Matrix4d T = Eigen::umeyama(su, current, false);
  return (T.topLeftCorner<3, 3>() * su).colwise() + T.topRightCorner<3, 1>();
}

double MaxRotationAngle(const lattice::LatticeModel& model, const Points& a, const Points& b) {
  lattice::Rotations Ra, Rb;
  lattice::ComputeRotations(model, a, &Ra);
  lattice::ComputeRotations(model, b, &Rb);
  double m = 0.0;
  for (size_t i = 0; i < Ra.size(); ++i) m = std::max(m, Eigen::AngleAxisd(Mat3(Ra[i].transpose() * Rb[i])).angle());
  return m;
}

void PlannerOptions::Validate(const std::string& prefix) const {
  if (!(switch_rmse > 0.0) || !std::isfinite(switch_rmse))
    InvalidArgument(prefix + ".switch_rmse", switch_rmse, "must be finite and > 0");
  if (!(max_step_angle >= 0.0) || !std::isfinite(max_step_angle))
    InvalidArgument(prefix + ".max_step_angle", max_step_angle, "must be finite and >= 0 (0 = off)");
  if (min_auto_steps < 1) InvalidArgument(prefix + ".min_auto_steps", min_auto_steps, "must be >= 1");
  if (max_unwraps < 0) InvalidArgument(prefix + ".max_unwraps", max_unwraps, "must be >= 0");
}

TargetPlanner::TargetPlanner(const lattice::LatticeModel& model, std::vector<Points> targets, std::vector<int> nodes,
                             PlannerOptions options)
    : model_(&model), nodes_(std::move(nodes)), opt_(options) {
  opt_.Validate();
  if (targets.empty()) InvalidArgument("servo.planner.targets.size", 0, "need at least one target");
  for (size_t k = 0; k < targets.size(); ++k) {
    if (targets[k].cols() != model.NumNodes())
      InvalidArgument("servo.planner.targets[" + std::to_string(k) + "].cols", targets[k].cols(),
                      "must equal the node count " + std::to_string(model.NumNodes()));
    if (!targets[k].allFinite()) InvalidArgument("servo.planner.targets[" + std::to_string(k) + "]", "non-finite", "must be finite");
  }
  if (nodes_.empty()) InvalidArgument("servo.planner.nodes.size", 0, "need at least one node");
  seq_ = std::move(targets);
  kinds_.assign(seq_.size(), "user");
  expanded_.assign(seq_.size(), 0);
}

void TargetPlanner::ExpandBefore(int index, const Points& s) {
  expanded_[index] = 1;
  if (opt_.max_step_angle <= 0.0) return;
  const Points goal = seq_[index];
  const int steps = std::max(opt_.min_auto_steps,
                             static_cast<int>(std::ceil(MaxRotationAngle(*model_, s, goal) / opt_.max_step_angle)));
  std::vector<Points> mids;
  for (int k = 1; k < steps; ++k) mids.push_back(ArapInterpolate(*model_, s, goal, static_cast<double>(k) / steps));
  seq_.insert(seq_.begin() + index, mids.begin(), mids.end());
  kinds_.insert(kinds_.begin() + index, mids.size(), "interpolated");
  expanded_.insert(expanded_.begin() + index, mids.size(), 1);
}

PlannerUpdate TargetPlanner::Update(const Points& s, bool stalled) {
  if (s.cols() != model_->NumNodes()) InvalidArgument("servo.planner.s.cols", s.cols(), "must equal the node count");
  PlannerUpdate u;
  if (!expanded_[active_] && s.allFinite()) {
    const size_t before = seq_.size();
    ExpandBefore(active_, s);
    if (seq_.size() != before) u.event = "interpolate";
  }
  u.rmse = s.allFinite() ? LatticeRmse(s, seq_[active_], nodes_) : std::numeric_limits<double>::quiet_NaN();
  const bool last = active_ + 1 == static_cast<int>(seq_.size());
  if (!last && u.rmse < opt_.switch_rmse) {
    ++active_;
    u.switched = true;
    u.event = "reached";
  } else if (stalled && s.allFinite()) {
    if (opt_.unwrap_on_stall && unwraps_ < opt_.max_unwraps && kinds_[active_] != "unwrap") {
      ++unwraps_;
      seq_.insert(seq_.begin() + active_, UnwrapTarget(*model_, s));
      kinds_.insert(kinds_.begin() + active_, "unwrap");
      expanded_.insert(expanded_.begin() + active_, 1);
      // Re-plan the interpolations to the goal from the unwrapped shape once it is reached.
      if (active_ + 1 < static_cast<int>(seq_.size()) && kinds_[active_ + 1] == "user") expanded_[active_ + 1] = 0;
      u.switched = true;
      u.event = "unwrap";
    } else if (opt_.switch_on_stall && !last) {
      ++active_;
      u.switched = true;
      u.event = "stall";
    }
  }
  if (!expanded_[active_] && s.allFinite()) ExpandBefore(active_, s);
  u.index = active_;
  u.count = static_cast<int>(seq_.size());
  u.target = &seq_[active_];
  int users_after = 0;
  for (size_t k = active_ + 1; k < kinds_.size(); ++k) users_after += kinds_[k] == "user";
  u.is_final = users_after == 0 && kinds_[active_] == "user";
  return u;
}

}  // namespace sb::servo
