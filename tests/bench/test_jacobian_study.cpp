// `softbench jacobians` compares like with like: exact vs a converged numeric derivative at the
// same point (with a perturbed-Hessian negative control), a reference that did not converge is
// flagged and left out, and the dumped inputs reproduce the dumped J_sp through the library.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "episode_run.h"
#include "jacobian_same_point.h"
#include "softbench/bench/jacobians.h"
#include "softbench/servo/arap_hessian.h"
#include "softbench/servo/grasp.h"
#include "softbench/servo/jacobian.h"

using namespace sb;
using namespace sb::bench;

namespace {

// Short episodes: the servo phase's first frame is all these tests need.
const std::vector<std::string> kShort = {"stop.duration=0.2", "object.surface_samples=300",
                                         "sim.dt=0.016666666666666666"};

std::string Scratch(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / fmt::format("softbench-jacstudy-{}-{}", getpid(), tag);
  std::filesystem::remove_all(d);
  return d.string();
}

// A one-frame study of a shipped scenario (servo frame 0, short episode, no plots).
JacobiansCommandOptions OneFrame(const std::string& scenario, const std::string& tag) {
  JacobiansCommandOptions o;
  o.scenario = std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/" + scenario + ".yaml";
  o.out_dir = Scratch(tag);
  o.frames = "0,";
  o.twists = 2;
  o.plots = false;
  o.set = kShort;
  return o;
}

// Runs the command; returns what it printed (the summary table).
std::string RunQuiet(const JacobiansCommandOptions& o, int* rc) {
  std::ostringstream table;
  auto* old = std::cout.rdbuf(table.rdbuf());
  *rc = JacobiansCommand(o);
  std::cout.rdbuf(old);
  return table.str();
}

// −H_rr⁻¹ H_rg G (dense), r = servoed ∪ free (servoed first), from a given H.
Eigen::MatrixXd DenseJsp(const Eigen::MatrixXd& H, const servo::NodePartition& p, const Points& s,
                         const std::vector<Isometry3>& X_WG) {
  std::vector<int> r(p.servoed.begin(), p.servoed.end());
  r.insert(r.end(), p.free.begin(), p.free.end());
  const std::vector<int> g = p.AllGripped();
  Eigen::MatrixXd Hrr(3 * r.size(), 3 * r.size()), Hrg(3 * r.size(), 3 * g.size());
  for (size_t a = 0; a < r.size(); ++a) {
    for (size_t b = 0; b < r.size(); ++b) Hrr.block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * r[a], 3 * r[b]);
    for (size_t b = 0; b < g.size(); ++b) Hrg.block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * r[a], 3 * g[b]);
  }
  std::vector<Vec3> o;
  for (const auto& X : X_WG) o.push_back(X.translation());
  const Eigen::MatrixXd J = -Hrr.partialPivLu().solve(Hrg * servo::GraspMatrix(p, s, o));
  return J.topRows(3 * p.servoed.size());
}

}  // namespace

TEST_CASE("exact equals the numeric derivative at the ARAP equilibrium (< 1e-6) on sheet, volume and rope",
          "[jacobians][slow]") {
  for (const char* task : {"T2.1", "T3.3", "T1.2"}) {
    bool probed = false;
    EpisodeOptions eo;
    eo.servo_probe = [&](const ServoProbeContext& c) {
      if (c.step != 0) return;
      probed = true;
      const auto& part = *c.partition;
      const EquilibriumPoint eq = EquilibriumFrom(*c.model, part, *c.s);
      INFO(task << ": equilibrium residual " << eq.residual_m << " m, drift " << eq.drift_rms_m << " m");
      REQUIRE(eq.converged);
      servo::JacobianInput in;
      in.s = &eq.s;
      in.R = &eq.R;
      in.X_WG = c.X_WG;
      const servo::JacobianResult ref = servo::MakeNumericJacobian(*c.model, part, FixedResidualOptions())->Compute(in);
      REQUIRE(ref.status == servo::JacobianStatus::kOk);
      const servo::JacobianResult ex = servo::MakeJacobian("exact", *c.model, part)->Compute(in);
      const double e = RelErr(ex.J_sp, ref.J_sp);
      // The same comparison on a dense H (the negative control's baseline), then with the
      // Hessian's rotation part perturbed by 0.1 %: the comparison must see that.
      servo::ArapHessian hess(*c.model);
      REQUIRE(hess.Assemble(eq.s, eq.R));
      const Eigen::MatrixXd H(hess.H());
      hess.AssembleLaplacian();
      const Eigen::MatrixXd Lp(hess.H());
      const double e_dense = RelErr(DenseJsp(H, part, eq.s, c.X_WG), ref.J_sp);
      const double e_pert = RelErr(DenseJsp(Lp + 1.001 * (H - Lp), part, eq.s, c.X_WG), ref.J_sp);
      // At s^c itself: exact vs the derivative that keeps the free nodes' residual fixed.
      servo::JacobianInput in_c;
      in_c.s = c.s;
      in_c.R = c.R;
      in_c.X_WG = c.X_WG;
      const servo::JacobianResult ref_c = servo::MakeNumericJacobian(*c.model, part, FixedResidualOptions())->Compute(in_c);
      const servo::JacobianResult ex_c = servo::MakeJacobian("exact", *c.model, part)->Compute(in_c);
      const double e_c = ref_c.status == servo::JacobianStatus::kOk ? RelErr(ex_c.J_sp, ref_c.J_sp) : NAN;
      std::printf("[same point] %s: exact vs numeric at the equilibrium %.2e (dense %.2e, perturbed H %.2e); at s^c "
                  "(fixed residual) %.2e; drift %.1f mm\n",
                  task, e, e_dense, e_pert, e_c, 1e3 * eq.drift_rms_m);
      INFO("exact " << e << " dense " << e_dense << " perturbed " << e_pert << " at s^c " << e_c);
      CHECK(e < 1e-6);
      CHECK(e_dense < 1e-6);
      CHECK(e_pert > 1e-5);
      CHECK(e_c < 1e-6);
    };
    testing::RunShipped(task, kShort, "samepoint", eo);
    CHECK(probed);
  }
}

TEST_CASE("A numeric reference that did not converge is flagged and left out (cap of 10 iterations)",
          "[jacobians][slow]") {
  for (int cap : {10, 0}) {
    JacobiansCommandOptions o = OneFrame("T2.1", "cap" + std::to_string(cap));
    o.reference_max_iterations = cap;
    int rc = 0;
    const std::string table = RunQuiet(o, &rc);
    CHECK((rc == 0 || rc == 3));
    std::ifstream f(o.out_dir + "/jacobians.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    REQUIRE(j["frames"].size() == 1);
    const bool capped = cap == 10;
    INFO("cap " << cap << "\n" << table);
    CHECK(j["frames"][0]["numeric_status"] == (capped ? "not_converged" : "ok"));
    CHECK(j["references"]["numeric_not_converged_frames"] == (capped ? 1 : 0));
    CHECK((table.find("numeric not_converged 1/1") != std::string::npos) == capped);
    for (const auto& v : j["variants"]) {
      INFO(v["name"]);
      CHECK(v["rel_err_vs_numeric"].is_null() == capped);  // excluded from the medians when capped
      if (v["name"] == "exact") CHECK(v["rel_err_at_equilibrium"].get<double>() < 1e-6);  // its own reference converged
    }
    std::filesystem::remove_all(o.out_dir);
  }
}

namespace {

std::vector<std::vector<double>> ReadCsv(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

Points ReadPoints(const std::string& path) {
  const auto rows = ReadCsv(path);
  Points P(3, rows.size());
  for (size_t i = 0; i < rows.size(); ++i) P.col(i) = Vec3(rows[i][1], rows[i][2], rows[i][3]);
  return P;
}

Eigen::MatrixXd ReadMtx(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  std::string line;
  while (std::getline(f, line) && line[0] == '%') {
  }
  std::stringstream hdr(line);
  int rows = 0, cols = 0;
  hdr >> rows >> cols;
  Eigen::MatrixXd J(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) f >> J(r, c);
  return J;
}

}  // namespace

TEST_CASE("The dumped inputs reproduce the dumped J_sp through the library", "[jacobians][slow]") {
  JacobiansCommandOptions o = OneFrame("T3.3", "dump");
  o.dump = true;
  int rc = 0;
  RunQuiet(o, &rc);
  const std::string in = o.out_dir + "/matrices/step0_inputs";
  // The lattice: rebuilt from the rest cloud and the options, it has the dumped nodes and edges.
  std::ifstream lf(in + "/lattice.json");
  const nlohmann::json lj = nlohmann::json::parse(lf);
  lattice::LatticeOptions lo;
  lo.nodes = lj["nodes"].get<std::array<int, 3>>();
  lo.margin = lj["margin"].get<double>();
  lo.weights = lj["weights"] == "cotangent" ? lattice::EdgeWeights::kCotangent : lattice::EdgeWeights::kUniform;
  lo.prune_empty_cells = lj["prune_empty_cells"].get<bool>();
  REQUIRE_FALSE(lj.contains("axes"));
  const lattice::LatticeModel m = lattice::LatticeModel::Build(ReadPoints(in + "/rest_points.csv"), lo);
  CHECK(m.RestNodes() == ReadPoints(in + "/rest_nodes.csv"));
  const auto edges = ReadCsv(in + "/edges.csv");
  REQUIRE(edges.size() == m.NeighbourIndices().size());
  for (int i = 0, e = 0; i < m.NumNodes(); ++i)
    for (int k = m.NeighbourOffsets()[i]; k < m.NeighbourOffsets()[i + 1]; ++k, ++e) {
      CHECK(edges[e][0] == i);
      CHECK(edges[e][1] == m.NeighbourIndices()[k]);
      CHECK(edges[e][2] == m.NeighbourWeights()[k]);
    }
  CHECK(ReadCsv(in + "/tets.csv").size() == static_cast<size_t>(m.NumTets()));
  // The state: s^c, the tracker's rotations, the partition, the gripper poses.
  const Points s = ReadPoints(in + "/current_nodes.csv");
  lattice::Rotations R;
  for (const auto& r : ReadCsv(in + "/rotations.csv")) {
    Mat3 Ri;
    Ri << r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9];
    R.push_back(Ri);
  }
  std::ifstream pf(in + "/partition.json");
  const nlohmann::json pj = nlohmann::json::parse(pf);
  servo::NodePartition p;
  p.gripped = pj["gripped"].get<std::vector<std::vector<int>>>();
  p.servoed = pj["servoed"].get<std::vector<int>>();
  p.free = pj["free"].get<std::vector<int>>();
  std::vector<Isometry3> X_WG;
  for (const auto& g : ReadCsv(in + "/grippers.csv")) {
    Isometry3 X = Isometry3::Identity();
    X.translation() = Vec3(g[1], g[2], g[3]);
    X.linear() << g[4], g[5], g[6], g[7], g[8], g[9], g[10], g[11], g[12];
    X_WG.push_back(X);
  }
  servo::JacobianInput ji;
  ji.s = &s;
  ji.R = &R;
  ji.X_WG = X_WG;
  const Eigen::MatrixXd dumped = ReadMtx(o.out_dir + "/matrices/step0_exact.mtx");
  const Eigen::MatrixXd again = servo::MakeJacobian("exact", m, p)->Compute(ji).J_sp;
  const Eigen::MatrixXd paper = servo::MakeJacobian("paper", m, p)->Compute(ji).J_sp;
  const Eigen::MatrixXd paper_dumped = ReadMtx(o.out_dir + "/matrices/step0_paper.mtx");
  INFO("exact " << RelErr(again, dumped) << " paper " << RelErr(paper, paper_dumped));
  CHECK(RelErr(again, dumped) < 1e-12);
  CHECK(RelErr(paper, paper_dumped) < 1e-12);
  // Negative control: the grasp origins matter (1 cm off changes the rotation columns).
  for (auto& X : ji.X_WG) X.translation() += Vec3(0.01, 0, 0);
  CHECK(RelErr(servo::MakeJacobian("exact", m, p)->Compute(ji).J_sp, dumped) > 1e-3);
  std::filesystem::remove_all(o.out_dir);
}
