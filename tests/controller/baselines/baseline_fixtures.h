#pragma once
/// Engine-free fixtures for the baseline controllers: rigid grippers integrated with
/// sb::IntegrateTwist, a flat sheet of rest points, a synthetic linear "object" whose points
/// move as p = p_rest + A·q (q = the grippers' stacked pose change since the grasp), and a
/// driver that runs a controller through the bench's call order.
#include <cmath>
#include <functional>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "softbench/baselines/tracked_points.h"
#include "softbench/baselines/twist_tools.h"
#include "softbench/common/camera.h"
#include "softbench/controller/controller.h"

namespace sb::ctrl::testing {

/// A 0.3 × 0.2 m sheet of rest points in the plane z = 0.25, spacing 1 cm.
inline Points SheetRest() {
  std::vector<Vec3> P;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 20; ++j) P.emplace_back(-0.15 + 0.01 * i, -0.10 + 0.01 * j, 0.25);
  Points out(3, static_cast<Eigen::Index>(P.size()));
  for (size_t k = 0; k < P.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = P[k];
  return out;
}

/// Rest points within `radius` of `centre`.
inline std::vector<int> Within(const Points& P, const Vec3& centre, double radius) {
  std::vector<int> idx;
  for (int i = 0; i < P.cols(); ++i)
    if ((P.col(i) - centre).norm() <= radius) idx.push_back(i);
  return idx;
}

/// Two grippers at the sheet's short edges, identity orientation.
inline std::vector<Isometry3> SheetGrippers() {
  std::vector<Isometry3> X(2, Isometry3::Identity());
  X[0].translation() = Vec3(-0.14, 0, 0.25);
  X[1].translation() = Vec3(0.14, 0, 0.25);
  return X;
}

inline EpisodeInfo SheetInfo(const std::vector<bool>& allowed = std::vector<bool>(6, true)) {
  EpisodeInfo info;
  info.object_kind = "paper";
  info.rest_cloud = SheetRest();
  for (int i = 0; i < info.rest_cloud.cols(); ++i) info.region.push_back(i);
  info.num_grippers = 2;
  info.gripper_names = {"left", "right"};
  info.allowed = allowed;
  info.camera.X_WC = LookAt(Vec3(0, 0.2, 0.9), Vec3(0, 0, 0.25));
  return info;
}

inline Grasp SheetGrasp(const EpisodeInfo& info, bool regrasp = false) {
  Grasp g;
  g.regrasp = regrasp;
  g.X_WG = SheetGrippers();
  for (const auto& X : g.X_WG) g.held.push_back(Within(info.rest_cloud, X.translation(), 0.02));
  return g;
}

inline Eigen::VectorXd StackedDelta(const std::vector<Isometry3>& from, const std::vector<Isometry3>& to) {
  Eigen::VectorXd q(6 * static_cast<Eigen::Index>(from.size()));
  for (size_t g = 0; g < from.size(); ++g) q.segment<6>(6 * g) = PoseDelta(from[g], to[g]);
  return q;
}

/// p = p_rest + A q, q = StackedDelta(grasp poses, observed poses); optional Gaussian noise
/// of `sigma` [m] per coordinate per frame. A: 3N × 6G (rows as the feature Jacobian).
class LinearObject final : public PointTracker {
 public:
  LinearObject(Eigen::MatrixXd A, double sigma = 0.0, unsigned seed = 1)
      : A_(std::move(A)), sigma_(sigma), rng_(seed) {}
  void Begin(const EpisodeInfo& info) override {
    rest_ = info.rest_cloud;
    p_ = rest_;
  }
  void OnGrasp(const Grasp& grasp) override {
    X0_ = grasp.X_WG;
    p_ = rest_;
  }
  bool Update(const Observation& frame, std::string*) override {
    const Eigen::VectorXd d = A_ * StackedDelta(X0_, frame.X_WG);
    p_ = rest_ + Eigen::Map<const Points>(d.data(), 3, rest_.cols());
    std::normal_distribution<double> n(0.0, sigma_);
    if (sigma_ > 0)
      for (Eigen::Index k = 0; k < p_.size(); ++k) p_.data()[k] += n(rng_);
    return true;
  }
  const Points& Estimate() const override { return p_; }

 private:
  Eigen::MatrixXd A_;
  double sigma_;
  std::mt19937 rng_;
  Points rest_, p_;
  std::vector<Isometry3> X0_;
};

/// What a run of the servo phase did.
struct ServoRun {
  std::vector<Isometry3> X_final;
  int frames = 0;
  bool done = false;
  std::string reason;
  double max_v = 0, max_w = 0;  ///< largest commanded |v| [m/s], |ω| [rad/s] of any gripper
  double max_forbidden = 0;     ///< largest |component| the mask forbids
  bool finite = true, counts_ok = true, names_ok = true;
  std::vector<double> estimates;  ///< Report::estimate per servo frame
};

inline bool DiagnosticNamesOk(const Diagnostics& d) {
  static const std::regex name("[a-z0-9_]+");
  for (const auto& [k, v] : d.values)
    if (!std::regex_match(k, name) || !std::isfinite(v)) return false;
  for (const auto& [k, v] : d.labels)
    if (!std::regex_match(k, name)) return false;
  return true;
}

/// Runs the bench's call order with rigid grippers: grasp at SheetGrippers(), `desired`
/// poses reached over the desired phase (straight-line path, 30 frames), an optional regrasp,
/// then `initial` poses, then up to `max_frames` servo frames integrating the commanded
/// twists with IntegrateTwist (no bench-side masking: what the controller commands is what
/// moves). Stops at done.
inline ServoRun RunEpisode(Controller& c, const EpisodeInfo& info, const std::vector<Isometry3>& desired,
                           const std::vector<Isometry3>& initial, int max_frames, bool regrasp = false) {
  ServoRun run;
  const PointCloud cloud{info.rest_cloud};  // the controllers under test ignore it or use a fake tracker
  double time = 0;
  std::vector<Isometry3> X = SheetGrippers();
  auto observe = [&](const std::string& phase) {
    Observation o;
    time += info.dt;
    o.time = time;
    o.phase = phase;
    o.cloud = &cloud;
    o.X_WG = X;
    const Report r = c.Observe(o);
    run.names_ok = run.names_ok && DiagnosticNamesOk(r.diagnostics);
    return r;
  };
  auto path = [&](const std::vector<Isometry3>& from, const std::vector<Isometry3>& to, const std::string& phase) {
    for (int f = 1; f <= 30; ++f) {
      for (size_t g = 0; g < X.size(); ++g) {
        const Vec6 d = PoseDelta(from[g], to[g]) * (f / 30.0);
        X[g] = IntegrateTwist(from[g], Twist::FromVector(d), 1.0);
      }
      observe(phase);
    }
  };
  c.Begin(info);
  c.OnGrasp(SheetGrasp(info));
  observe("grasp");
  path(SheetGrippers(), desired, "desired");
  observe("desired_settle");
  c.OnDesiredShape();
  std::vector<Isometry3> start = X;
  if (regrasp) {
    c.OnGrasp(SheetGrasp(info, true));
    X = start = SheetGrippers();
    observe("regrasp");
  }
  path(start, initial, "initial");
  observe("initial_settle");
  c.OnServoStart();
  for (int f = 0; f < max_frames; ++f) {
    const Action a = c.Act(f * info.dt);
    run.names_ok = run.names_ok && DiagnosticNamesOk(a.diagnostics);
    run.counts_ok = run.counts_ok && static_cast<int>(a.twists.size()) == info.num_grippers;
    if (!run.counts_ok) break;
    for (size_t g = 0; g < X.size(); ++g) {
      const Twist& t = a.twists[g];
      run.finite = run.finite && t.IsFinite();
      run.max_v = std::max(run.max_v, t.v.norm());
      run.max_w = std::max(run.max_w, t.w.norm());
      const Vec6 x = t.AsVector();
      for (int k = 0; k < 6; ++k)
        if (!info.allowed[k]) run.max_forbidden = std::max(run.max_forbidden, std::abs(x(k)));
    }
    if (a.done) {
      run.done = true;
      run.reason = a.reason;
      break;
    }
    for (size_t g = 0; g < X.size(); ++g) X[g] = IntegrateTwist(X[g], a.twists[g], info.dt);
    ++run.frames;
    run.estimates.push_back(observe("servo").estimate);
  }
  run.X_final = X;
  return run;
}

/// `X` moved by (dx, dy, dz) [m] and rotated by `angle` [rad] about `axis` (world frame).
inline Isometry3 Moved(const Isometry3& X, const Vec3& d, const Vec3& axis = Vec3::UnitZ(), double angle = 0) {
  Isometry3 Y = X;
  Y.translation() += d;
  Y.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * X.linear();
  return Y;
}

}  // namespace sb::ctrl::testing
