// Runtime faults are recorded, not hidden: short real episodes (Bullet + OSMesa +
// tracker + servo) driven into each fault class must end with that status and a message,
// keep their partial steps.csv, and write no NaN/inf in any results file. Plus the servo API
// fed a non-finite or singular Jacobian (a status, a finite command).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <fmt/format.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "softbench/lattice/lattice.h"
#include "softbench/servo/partition.h"
#include "softbench/servo/servo.h"

using namespace sb;
using namespace sb::bench;
namespace fs = std::filesystem;

namespace {

// A tiny rope task: 0.4 s desired + 0.4 s initial path, 200 surface samples, 6x3x3 lattice,
// 1.5 s servo cap. Each fault row perturbs it with --set overrides.
const char* kTiny = R"(name: tiny
object: {kind: rope, surface_samples: 200}
lattice: {nodes: [6, 3, 3]}
grippers:
  - {name: a, grasp: [-0.35, 0, 0]}
  - {name: b, grasp: [0.35, 0, 0]}
desired_path:
  settle: 0
  segments:
    - duration: 0.4
      grippers: [{translate: [0.02, 0, 0.02]}, {translate: [-0.02, 0, 0.02]}]
initial_path:
  settle: 0
  segments:
    - duration: 0.4
      grippers: [{translate: [0.02, 0.02, 0]}, {translate: [-0.02, -0.02, 0]}]
camera: {eye: [0, -0.5, 0.9], target: [0, 0, 0.3]}
stop: {duration: 1.5}
)";

struct Out {
  nlohmann::json summary;
  std::string summary_text, steps_text;
  int step_rows = 0;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every number in the JSON is finite (null stands for a missing one).
bool AllFinite(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_object() || j.is_array())
    for (const auto& x : j)
      if (!AllFinite(x)) return false;
  return true;
}

Out Run(const std::string& tag, const std::vector<std::string>& set) {
  std::vector<Override> ov;
  for (const auto& s : set) ov.push_back(ParseOverride(s));
  const Scenario s = ParseScenario(kTiny, "tiny.yaml", ov);
  const fs::path dir = fs::temp_directory_path() / fmt::format("softbench-faults-{}-{}", getpid(), tag);
  fs::remove_all(dir);
  EpisodeOptions eo;
  eo.plots = false;
  const nlohmann::json ret = RunEpisode(s, dir.string(), eo);
  Out o;
  REQUIRE(fs::exists(dir / "summary.json"));
  o.summary_text = Slurp(dir / "summary.json");
  o.summary = nlohmann::json::parse(o.summary_text);  // NaN/inf would not even parse as JSON
  CHECK(o.summary["status"] == ret["status"]);
  REQUIRE(fs::exists(dir / "steps.csv"));
  o.steps_text = Slurp(dir / "steps.csv");
  std::istringstream lines(o.steps_text);
  std::string line;
  while (std::getline(lines, line)) ++o.step_rows;
  --o.step_rows;  // header
  fs::remove_all(dir);
  return o;
}

void CheckRecorded(const Out& o, const std::string& status, const std::string& message_part) {
  INFO(o.summary_text);
  CHECK(o.summary["status"] == status);
  CHECK_THAT(o.summary["message"].get<std::string>(), Catch::Contains(message_part));
  CHECK(AllFinite(o.summary));
  for (const char* bad : {"nan", "NaN", "inf", "Inf"}) {
    CHECK(o.summary_text.find(bad) == std::string::npos);
    CHECK(o.steps_text.find(bad) == std::string::npos);
  }
  CHECK(o.step_rows > 0);  // the partial steps.csv is kept
  std::cout << fmt::format("runtime fault: status {} after {} steps.csv rows: {}\n", status, o.step_rows,
                           o.summary["message"].get<std::string>());
}

}  // namespace

TEST_CASE("fault: object out of view -> tracking_lost, partial steps kept, no NaN", "[bench][faults][slow]") {
  // The camera looks straight up, away from the rope: no object pixel in any frame.
  const Out o = Run("away", {"camera.target=[0,0,2]", "camera.eye=[0,0,1]"});
  CheckRecorded(o, "tracking_lost", "tracking lost");
  CHECK_THAT(o.steps_text, Catch::Contains("no_points"));
  // Negative control: the same tiny task with the camera on the rope does not lose tracking.
  const Out ok = Run("ok", {});
  INFO(ok.summary_text);
  CHECK(ok.summary["status"] != "tracking_lost");
  CHECK(ok.summary["status"] != "error");
  CHECK(AllFinite(ok.summary));
  CHECK(ok.step_rows > o.step_rows);
}

TEST_CASE("fault: absurd stiffness -> a fault status (diverged or tracking_lost), no NaN", "[bench][faults][slow]") {
  // E = 1 Pa: the rope cannot carry its own weight. With Bullet's capped, unpreconditioned CG its
  // tets inverted / ran away ("diverged"); solved to tolerance (step-matrix preconditioner) it
  // collapses under gravity and falls out of the camera's view ("tracking_lost"). Either way the
  // run ends as a recorded status with finite files.
  const Out o = Run("soft", {"object.stiffness.youngs_modulus=1"});
  INFO(o.summary_text);
  const std::string st = o.summary["status"].get<std::string>();
  CHECK((st == "diverged" || st == "tracking_lost"));
  CHECK(AllFinite(o.summary));
  CHECK(o.steps_text.find("nan") == std::string::npos);
}

TEST_CASE("fault: servo region impossible on the lattice -> configuration error, step cap -> stalled", "[bench][faults][slow]") {
  // 100 sections along a 6-node lattice axis: known only once the lattice is built. A
  // configuration error found at run time is the caller's (the CLI exits 2), not an episode.
  const Scenario s = ParseScenario(
      kTiny, "tiny.yaml",
      {ParseOverride("servo.region.kind=sections"), ParseOverride("servo.region.of=100"), ParseOverride("servo.region.sections=[100]")});
  const fs::path dir = fs::temp_directory_path() / fmt::format("softbench-faults-{}-region", getpid());
  EpisodeOptions eo;
  eo.plots = false;
  CHECK_THROWS_WITH(RunEpisode(s, dir.string(), eo), Catch::Contains("servo.region") && Catch::Contains("100"));
  fs::remove_all(dir);
  // The step cap is a status too.
  const Out c = Run("cap", {"stop.max_steps=2"});
  CheckRecorded(c, "stalled", "servo-phase cap reached (2 steps)");
}

TEST_CASE("bad grasp point against the resolved object size is a clear error", "[bench][faults]") {
  // size is the kind default (0.7 m rope) here, known only once the engine resolved it.
  const Scenario s = ParseScenario(kTiny, "tiny.yaml", {ParseOverride("grippers[1].grasp=[0.8,0,0]")});
  const fs::path dir = fs::temp_directory_path() / fmt::format("softbench-faults-{}-grasp", getpid());
  EpisodeOptions eo;
  eo.plots = false;
  CHECK_THROWS_WITH(RunEpisode(s, dir.string(), eo),
                    Catch::Contains("grippers[1].grasp[0] = 0.8") && Catch::Contains("extent"));
  fs::remove_all(dir);
}

namespace {
lattice::LatticeModel BoxLattice() {
  Points p(3, 8 * 4 * 3);
  int k = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 4; ++j)
      for (int l = 0; l < 3; ++l) p.col(k++) = Vec3(0.04 * i, 0.02 * j, 0.02 * l);
  lattice::LatticeOptions lo;
  lo.nodes = {5, 3, 2};
  return lattice::LatticeModel::Build(p, lo);
}
}  // namespace

TEST_CASE("servo fed a non-finite or singular Jacobian: status and a finite, bounded command", "[bench][faults]") {
  const lattice::LatticeModel m = BoxLattice();
  const Points rest = m.RestNodes();
  std::vector<Vec3> origins = {rest.col(0), rest.col(m.NumNodes() - 1)};
  const auto gripped = servo::NearestNodes(rest, origins, 2);
  std::vector<int> all;
  for (int i = 0; i < m.NumNodes(); ++i) all.push_back(i);
  const servo::NodePartition part = servo::MakePartition(m, gripped, servo::Without(all, gripped));
  std::vector<Isometry3> X(2, Isometry3::Identity());
  X[0].translation() = origins[0];
  X[1].translation() = origins[1];
  Points target = rest;
  target.row(2).array() += 0.01;  // a non-zero error, so a command is asked for
  auto run = [&](double fill) {
    auto jac = servo::MakeFunctionJacobian("fault", [&part, fill](const servo::JacobianInput&) {
      servo::JacobianResult r;
      r.J_sp = Eigen::MatrixXd::Constant(3 * static_cast<int>(part.servoed.size()), 12, fill);
      servo::FinishJacobian(&r);
      return r;
    });
    servo::ShapeServo sv(m, part, servo::ServoOptions{}, std::move(jac));
    servo::ServoInput in;
    in.s = &rest;
    in.target = &target;
    in.X_WG = X;
    in.time = 5.0;
    return sv.Step(in);
  };
  for (double fill : {std::nan(""), std::numeric_limits<double>::infinity(), 0.0}) {
    INFO("J filled with " << fill);
    const servo::ServoResult r = run(fill);
    CHECK((r.status == servo::ServoStatus::kSingular || r.status == servo::ServoStatus::kNonFinite));
    CHECK(r.jacobian_status != servo::JacobianStatus::kOk);
    REQUIRE(r.twists.size() == 2);
    for (const Twist& t : r.twists) CHECK(t.AsVector().allFinite());
  }
  // Negative control: a well-conditioned J gives status ok and a non-zero command.
  auto good = servo::MakeFunctionJacobian("good", [&part](const servo::JacobianInput&) {
    servo::JacobianResult r;
    r.J_sp = Eigen::MatrixXd::Zero(3 * static_cast<int>(part.servoed.size()), 12);
    for (int i = 0; i < r.J_sp.rows(); ++i) r.J_sp(i, i % 12) = 1.0;
    servo::FinishJacobian(&r);
    return r;
  });
  servo::ShapeServo sv(m, part, servo::ServoOptions{}, std::move(good));
  servo::ServoInput in;
  in.s = &rest;
  in.target = &target;
  in.X_WG = X;
  in.time = 5.0;
  const servo::ServoResult r = sv.Step(in);
  CHECK(r.status == servo::ServoStatus::kOk);
  CHECK(r.twists[0].AsVector().norm() + r.twists[1].AsVector().norm() > 0);
}
