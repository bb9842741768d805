// Like-with-like Jacobian comparisons (jacobian_same_point.h).
#include "jacobian_same_point.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "softbench/bench/results_io.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/residual_solver.h"

namespace sb::bench {

namespace {
std::vector<int> NonGripped(const servo::NodePartition& p) {
  std::vector<int> r(p.servoed.begin(), p.servoed.end());
  r.insert(r.end(), p.free.begin(), p.free.end());
  return r;
}
}  // namespace

EquilibriumPoint EquilibriumFrom(const lattice::LatticeModel& model, const servo::NodePartition& p, const Points& s,
                                 int flipflop_cap, double residual_tolerance) {
  EquilibriumPoint e;
  e.s = s;
  const std::vector<int> g = p.AllGripped();
  Points sg(3, static_cast<int>(g.size()));
  for (size_t k = 0; k < g.size(); ++k) sg.col(static_cast<int>(k)) = s.col(g[k]);
  const lattice::ArapSolver arap(model, g);
  const lattice::ArapSolveResult fr = arap.Solve(sg, &e.s, nullptr, {flipflop_cap, 1e-13});
  e.flipflop_iterations = fr.iterations;
  servo::ResidualSolver rs(model, NonGripped(p));
  const Points zero = Points::Zero(3, model.NumNodes());
  if (e.s.allFinite() && rs.Factor(e.s)) {
    const servo::ResidualSolveResult r = rs.Solve(zero, &e.s, {50, residual_tolerance});
    e.converged = r.converged;
    e.residual_m = r.residual;
    e.residual_iterations = r.iterations;
  } else {
    e.residual_m = NAN;
  }
  lattice::ComputeRotations(model, e.s, &e.R);
  double ss = 0.0;
  for (int a : p.servoed) ss += (e.s.col(a) - s.col(a)).squaredNorm();
  e.drift_rms_m = p.servoed.empty() ? NAN : std::sqrt(ss / p.servoed.size());
  return e;
}

servo::NumericJacobianOptions FixedResidualOptions() {
  servo::NumericJacobianOptions o;
  // Central differences err by ~h² times the response's curvature; at the rope's equilibrium
  // (T1.2, near a buckling point) that is 2e-4 at h = 1e-5 m, 2e-6 at 1e-6 and 2e-8 at 1e-7,
  // and the residual tolerance adds ~1e-13 m / h. 1e-7 m keeps both < 1e-6 on every object.
  o.step = 1e-7;
  o.per_node = false;
  o.method = servo::NumericMethod::kFixedResidual;
  o.residual = {50, 1e-13};
  return o;
}

double RelErr(const Eigen::MatrixXd& J, const Eigen::MatrixXd& ref) {
  if (J.size() == 0 || ref.size() == 0 || J.rows() != ref.rows() || J.cols() != ref.cols()) return NAN;
  const double n = ref.norm();
  return n > 0 ? (J - ref).norm() / n : NAN;
}

double MeanColumnCosine(const Eigen::MatrixXd& J, const Eigen::MatrixXd& ref) {
  if (J.size() == 0 || J.rows() != ref.rows() || J.cols() != ref.cols()) return NAN;
  double sum = 0.0;
  int n = 0;
  for (int c = 0; c < J.cols(); ++c) {
    const double d = J.col(c).norm() * ref.col(c).norm();
    if (d > 0) sum += J.col(c).dot(ref.col(c)) / d, ++n;
  }
  return n ? sum / n : NAN;
}

std::vector<PaperReadingSpec> PaperReadings() {
  using servo::PaperCoordinates;
  using servo::PaperRows;
  std::vector<PaperReadingSpec> v;
  for (PaperCoordinates c : {PaperCoordinates::kAbsolute, PaperCoordinates::kNodeRelative, PaperCoordinates::kCentroidRelative})
    for (PaperRows r : {PaperRows::kSummed, PaperRows::kFull})
      for (const char* f : {"world", "camera", "base"})
        v.push_back({fmt::format("{}/{}/{}", servo::ToString(c), servo::ToString(r), f), {c, r}, f});
  return v;
}

Isometry3 ReadingFrame(const std::string& frame, const Isometry3& X_WC, const lattice::LatticeModel& model) {
  if (frame == "world") return Isometry3::Identity();
  if (frame == "camera") return X_WC.inverse();
  if (frame == "base") {
    Isometry3 X_WB = Isometry3::Identity();
    X_WB.translation() = model.RestNodes().rowwise().mean() - Vec3(0.5, 0.0, 0.0);
    return X_WB.inverse();
  }
  throw std::invalid_argument("paper reading frame = " + frame + ": must be world, camera or base");
}

servo::JacobianResult PaperReadingJacobian(const lattice::LatticeModel& model, const servo::NodePartition& p,
                                           const Points& s, const lattice::Rotations& R,
                                           const std::vector<Isometry3>& X_WG, const servo::PaperReading& reading,
                                           const Isometry3& X_FW) {
  const Mat3 R_FW = X_FW.linear();
  Points s_F = (R_FW * s).colwise() + X_FW.translation();
  lattice::Rotations R_F(R.size());
  for (size_t i = 0; i < R.size(); ++i) R_F[i] = R_FW * R[i];
  std::vector<Isometry3> X_FG;
  for (const auto& X : X_WG) X_FG.push_back(X_FW * X);
  servo::JacobianInput in;
  in.s = &s_F;
  in.R = &R_F;
  in.X_WG = X_FG;
  servo::JacobianResult r = servo::MakePaperReadingJacobian(model, p, reading, "reading")->Compute(in);
  if (r.J_sg.size() == 0) return r;
  // Back to W: rotate each 3-row block and each 3-column block.
  Eigen::MatrixXd J = r.J_sg;
  for (int a = 0; a < J.rows() / 3; ++a)
    for (int b = 0; b < J.cols() / 3; ++b) J.block<3, 3>(3 * a, 3 * b) = R_FW.transpose() * J.block<3, 3>(3 * a, 3 * b) * R_FW;
  std::vector<Vec3> origins;
  for (const auto& X : X_WG) origins.push_back(X.translation());
  r.J_sg = J;
  r.J_sp = J * servo::GraspMatrix(p, s, origins);
  servo::FinishJacobian(&r);
  return r;
}

namespace {
std::string G(double v) { return fmt::format("{:.17g}", v); }
std::string PointsCsv(const char* header, const Points& P) {
  std::string t = std::string(header) + "\n";
  for (int i = 0; i < P.cols(); ++i) t += fmt::format("{},{},{},{}\n", i, G(P(0, i)), G(P(1, i)), G(P(2, i)));
  return t;
}
nlohmann::json PoseJson(const Isometry3& X) {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(X.matrix()(r, c));
    m.push_back(row);
  }
  return m;
}
}  // namespace

void DumpJacobianInputs(const std::string& dir, const lattice::LatticeModel& model, const servo::NodePartition& p,
                        const Points& s, const lattice::Rotations& R, const std::vector<Isometry3>& X_WG,
                        const Isometry3& X_WC) {
  std::filesystem::create_directories(dir);
  WriteFileAtomic(dir + "/rest_points.csv", PointsCsv("point,x,y,z", model.RestPoints()));
  const auto& o = model.Options();
  nlohmann::json lj{{"nodes", o.nodes},
                    {"margin", o.margin},
                    {"weights", o.weights == lattice::EdgeWeights::kCotangent ? "cotangent" : "uniform"},
                    {"prune_empty_cells", o.prune_empty_cells},
                    {"num_nodes", model.NumNodes()}};
  if (o.axes) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) a.push_back({(*o.axes)(r, 0), (*o.axes)(r, 1), (*o.axes)(r, 2)});
    lj["axes"] = a;
  }
  WriteFileAtomic(dir + "/lattice.json", lj.dump(2) + "\n");
  WriteFileAtomic(dir + "/rest_nodes.csv", PointsCsv("node,x,y,z", model.RestNodes()));
  WriteFileAtomic(dir + "/current_nodes.csv", PointsCsv("node,x,y,z", s));
  std::string t = "tet,a,b,c,d\n";
  for (int k = 0; k < model.NumTets(); ++k)
    t += fmt::format("{},{},{},{},{}\n", k, model.Tets()(0, k), model.Tets()(1, k), model.Tets()(2, k), model.Tets()(3, k));
  WriteFileAtomic(dir + "/tets.csv", t);
  t = "i,j,w_ij\n";
  for (int i = 0; i < model.NumNodes(); ++i)
    for (int e = model.NeighbourOffsets()[i]; e < model.NeighbourOffsets()[i + 1]; ++e)
      t += fmt::format("{},{},{}\n", i, model.NeighbourIndices()[e], G(model.NeighbourWeights()[e]));
  WriteFileAtomic(dir + "/edges.csv", t);
  t = "node,r00,r01,r02,r10,r11,r12,r20,r21,r22\n";
  for (size_t i = 0; i < R.size(); ++i) {
    t += std::to_string(i);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t += "," + G(R[i](r, c));
    t += "\n";
  }
  WriteFileAtomic(dir + "/rotations.csv", t);
  WriteFileAtomic(dir + "/partition.json",
                  nlohmann::json{{"gripped", p.gripped}, {"servoed", p.servoed}, {"free", p.free}}.dump() + "\n");
  t = "gripper,origin_x,origin_y,origin_z,r00,r01,r02,r10,r11,r12,r20,r21,r22\n";
  for (size_t l = 0; l < X_WG.size(); ++l) {
    const Vec3 o3 = X_WG[l].translation();
    t += fmt::format("{},{},{},{}", l, G(o3.x()), G(o3.y()), G(o3.z()));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t += "," + G(X_WG[l].linear()(r, c));
    t += "\n";
  }
  WriteFileAtomic(dir + "/grippers.csv", t);
  WriteFileAtomic(dir + "/camera.json", nlohmann::json{{"X_WC", PoseJson(X_WC)}}.dump(2) + "\n");
}

}  // namespace sb::bench
