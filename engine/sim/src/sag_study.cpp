#include "softbench/sim/sag_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "softbench/common/check.h"

namespace sb::sim {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

Eigen::VectorXd RestXO(const ObjectSpec& object, const ObjectMesh& mesh) {
  return (object.X_WO.inverse() * mesh.rest_nodes_W).row(0).transpose();
}

double AutoGripLength(const ObjectSpec& object, double grip_length) {
  if (grip_length > 0) return grip_length;
  // the sole's outline ends in a single point per layer; hold its heel/toe region instead
  if (object.kind == ObjectKind::kShoeSole) return 0.1 * object.size.x();
  return 1e-6;  // the first node layer
}

// Origin at the centroid of the held nodes, world-aligned axes.
Isometry3 GripPose(const ObjectMesh& mesh, const std::vector<int>& nodes) {
  Vec3 c = Vec3::Zero();
  for (int i : nodes) c += mesh.rest_nodes_W.col(i);
  Isometry3 X = Isometry3::Identity();
  X.translation() = c / static_cast<double>(nodes.size());
  return X;
}

double MeanSag(const ObjectMesh& mesh, const Points& x, const std::vector<int>& nodes) {
  double s = 0;
  for (int i : nodes) s += mesh.rest_nodes_W(2, i) - x(2, i);
  return s / static_cast<double>(nodes.size());
}

void HoldFixture(SimWorld* w, const ObjectSpec& object, SagFixture fixture, double grip_length) {
  const auto& mesh = w->mesh();
  const auto g0 = SagGripNodes(object, mesh, 0, grip_length);
  w->AddGripper({"end0", GripPose(mesh, g0), GraspSelector{g0, 0, 0.0}});
  if (fixture == SagFixture::kTwoEnds) {
    const auto g1 = SagGripNodes(object, mesh, 1, grip_length);
    w->AddGripper({"end1", GripPose(mesh, g1), GraspSelector{g1, 0, 0.0}});
  }
}

}  // namespace

void SagStudyOptions::Validate(const std::string& p) const {
  if (!(grip_length >= 0.0)) InvalidArgument(p + ".grip_length", grip_length, "must be >= 0");
  world.Validate(p + ".world");
  settle.Validate(p + ".settle");
}

std::vector<int> SagGripNodes(const ObjectSpec& object, const ObjectMesh& mesh, int end, double grip_length) {
  const Eigen::VectorXd xo = RestXO(object, mesh);
  const double g = AutoGripLength(object, grip_length);
  std::vector<int> out;
  for (int i = 0; i < mesh.NumNodes(); ++i)
    if (end == 0 ? xo[i] <= xo.minCoeff() + g : xo[i] >= xo.maxCoeff() - g) out.push_back(i);
  return out;
}

std::vector<int> SagMeasureNodes(const ObjectSpec& object, const ObjectMesh& mesh, SagFixture fixture) {
  if (fixture == SagFixture::kCantilever) return SagGripNodes(object, mesh, 1, 0.0);
  const Eigen::VectorXd xo = RestXO(object, mesh);
  const double mid = 0.5 * (xo.minCoeff() + xo.maxCoeff());
  const double dmin = (xo.array() - mid).abs().minCoeff();
  const double tol = object.kind == ObjectKind::kShoeSole ? 0.02 * object.size.x() : 1e-6;
  std::vector<int> out;
  for (int i = 0; i < mesh.NumNodes(); ++i)
    if (std::abs(xo[i] - mid) <= dmin + tol) out.push_back(i);
  return out;
}

std::vector<SagRow> RunSagStudy(const ObjectSpec& object, const std::vector<double>& stiffness,
                                const SagStudyOptions& options) {
  options.Validate();
  std::vector<SagRow> rows;
  for (double k : stiffness) {
    ObjectSpec spec = object;
    SetStiffness(&spec, k);
    SimWorld w(spec, options.world);
    HoldFixture(&w, spec, options.fixture, options.grip_length);
    const auto measure = SagMeasureNodes(spec, w.mesh(), options.fixture);
    const auto t0 = Clock::now();
    const StepResult r = w.Settle(options.settle);
    const auto t1 = Clock::now();
    SagRow row;
    row.stiffness = k;
    row.status = r.status;
    row.settle_steps = r.steps;
    row.wall_seconds = Seconds(t0, t1);
    row.wall_per_sim_second = r.sim_time > 0 ? row.wall_seconds / r.sim_time : 0.0;
    row.sag = MeanSag(w.mesh(), w.NodePositions(), measure);
    rows.push_back(row);
  }
  return rows;
}

CostReport MeasureCost(const ObjectSpec& object, const WorldOptions& world, int commands) {
  if (commands < 1) InvalidArgument("cost.commands", commands, "must be >= 1");
  CostReport rep;
  rep.object = ToString(object.kind);
  SimWorld w(object, world);
  rep.nodes = w.NumNodes();
  rep.tets = w.mesh().NumTets();
  HoldFixture(&w, object, SagFixture::kTwoEnds, 0.0);
  StepResult r = w.Settle();  // start from the hanging equilibrium (not timed)
  if (r.status == SimStatus::kDiverged) {
    rep.status = r.status;
    return rep;
  }
  // The notes' command: 5 cm/s up and 0.3 rad/s about y at one end, mirrored at the other.
  const std::vector<Twist> V = {Twist{Vec3(0, 0, 0.05), Vec3(0, 0.3, 0)}, Twist{Vec3(-0.05, 0, 0.05), Vec3(0, -0.3, 0)}};
  w.SetAllGripperTwists(V);
  auto t0 = Clock::now();
  r = w.Advance(1.0);
  auto t1 = Clock::now();
  rep.wall_per_sim_second = Seconds(t0, t1) / r.sim_time;
  w.SetAllGripperTwists({Twist{}, Twist{}});
  w.Settle();
  double wall = 0, steps = 0;
  for (int c = 0; c < commands; ++c) {
    // 0.1 s commands (5 mm, 1.7°), alternating direction so the object stays near rest
    std::vector<Twist> Vc = V;
    if (c % 2) for (auto& v : Vc) { v.v = -v.v; v.w = -v.w; }
    t0 = Clock::now();
    r = w.Command(Vc, 0.1);
    t1 = Clock::now();
    wall += Seconds(t0, t1);
    steps += r.steps;
    if (r.status != SimStatus::kOk) rep.status = r.status;
  }
  rep.wall_per_command = wall / commands;
  rep.steps_per_command = steps / commands;
  return rep;
}

std::string FormatSagTable(const ObjectSpec& object, const std::vector<SagRow>& rows) {
  std::ostringstream os;
  os << "| " << ToString(object.kind) << " " << StiffnessName(object.kind)
     << " | sag [mm] | status | settle steps | wall [s] | wall/sim-s |\n|---|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "| %.3g | %.3f | %s | %d | %.3f | %.3f |\n", r.stiffness, 1e3 * r.sag,
                  ToString(r.status).c_str(), r.settle_steps, r.wall_seconds, r.wall_per_sim_second);
    os << buf;
  }
  return os.str();
}

}  // namespace sb::sim
