#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "softbench/bench/sweep.h"

using namespace sb::bench;
namespace fs = std::filesystem;

namespace {
// A sweep "file" next to the shipped ones, so `scenario: T2.1` resolves like in assets/sweeps.
const std::string kFile = std::string(SOFTBENCH_ASSETS_DIR) + "/sweeps/test.yaml";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kTwoAxes = R"(
name: t
scenario: T2.1
seeds: [1, 2]
parameters:
  object.stiffness.youngs_modulus: [1e5, 1e6, 1e7]
  servo.jacobian: [exact, paper]
)";
}  // namespace

TEST_CASE("shipped sweeps load, validate every cell, and sweep >= 2 decades of stiffness", "[bench][sweep]") {
  for (const char* name : {"smoke", "stiffness-rope", "stiffness-paper", "stiffness-cloth", "stiffness-volumes"}) {
    INFO(name);
    const SweepSpec s = LoadSweep(ResolveSweepPath(name));
    const SweepPlan p = MakePlan(s);
    CHECK(!p.cells.empty());
    if (std::string(name) == "smoke") continue;
    REQUIRE(s.axes.size() == 1);
    const auto& v = s.axes[0].values;
    CHECK(v.size() >= 5);
    CHECK(std::stod(*v.back()[0]) / std::stod(*v.front()[0]) >= 100.0);
  }
}

TEST_CASE("mismatch sweep: sim Jacobian scales 0.1..10 plus the ARAP variants", "[bench][sweep]") {
  // Full validation needs servo.sim_stiffness_scale in the scenario schema (the sim-Jacobian
  // work); without it, check the file's structure only and say so.
  bool schema_has_scale = true;
  try {
    LoadScenario(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T2.1.yaml", {{"servo.sim_stiffness_scale", "1"}});
  } catch (const std::invalid_argument& e) {
    schema_has_scale = std::string(e.what()).find("unknown key") == std::string::npos;
  }
  if (!schema_has_scale) WARN("scenario schema lacks servo.sim_stiffness_scale: mismatch.yaml checked without scenarios");
  const std::string path = ResolveSweepPath("mismatch");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const SweepSpec s = ParseSweep(text.str(), path, {}, schema_has_scale);
  const SweepPlan p = MakePlan(s);
  REQUIRE(p.keys == std::vector<std::string>{"servo.jacobian", "servo.sim_stiffness_scale", "servo.jacobian_every"});
  CHECK(p.cells.size() == 2 * 7);
  // The ARAP anchors first (a cut-short run still has them); ~ leaves a key unset: not in the id.
  CHECK(p.cells[0].id == "T2.1_jacobian=exact_s1");
  CHECK((!p.cells[0].values[1] && !p.cells[0].values[2]));
  CHECK(p.cells[1].id == "T2.1_jacobian=paper_s1");
  CHECK(p.cells[2].id == "T2.1_jacobian=sim_sim_stiffness_scale=1_jacobian_every=60_s1");
  // Every k_model/k_true of the issue, once per scenario, on the sim cells only.
  std::vector<std::string> scales;
  for (int i = 0; i < 7; ++i)
    if (p.cells[i].values[1]) {
      CHECK(*p.cells[i].values[0] == "sim");
      scales.push_back(*p.cells[i].values[1]);
    }
  std::sort(scales.begin(), scales.end());
  CHECK(scales == std::vector<std::string>{"0.1", "0.3", "1", "10", "3"});
  CHECK(p.cells[7].id == "T3.1_jacobian=exact_s1");
}

TEST_CASE("sweep file validation names file, key path and value", "[bench][sweep]") {
  auto fails = [](const std::string& yaml, const std::string& what) {
    INFO(yaml);
    CHECK_THROWS_WITH(ParseSweep(yaml, kFile), Catch::Contains(what));
  };
  // Bad scenario key, with did-you-mean from the scenario schema, before anything runs.
  fails("{name: t, scenario: T2.1, parameters: {servo.gian: [0.5, 1]}}", "parameters.servo.gian[0] = 0.5");
  fails("{name: t, scenario: T2.1, parameters: {servo.gian: [0.5, 1]}}", "did you mean 'servo.gain'");
  fails("{name: t, scenario: T2.1, parameters: {servo.gian: [0.5, 1]}}", "test.yaml");
  // Bad value of a good key.
  fails("{name: t, scenario: T2.1, parameters: {object.stiffness.youngs_modulus: [1e5, -1]}}",
        "parameters.object.stiffness.youngs_modulus[1] = -1");
  fails("{name: t, scenario: T2.1, parameters: {servo.jacobian: [exact, magic]}}", "must be one of");
  // Empty list, bad structure, unknown top-level key.
  fails("{name: t, scenario: T2.1, parameters: {servo.gain: []}}", "parameters.servo.gain = []: needs at least one value");
  fails("{name: t, scenario: T2.1, parameters: {servo.gain: 0.5}}", "expected a list of values");
  fails("{name: t, scenario: T2.1, paramters: {servo.gain: [1]}}", "did you mean 'parameters'");
  fails("{name: t, parameters: {servo.gain: [1]}}", "scenario = (missing)");
  fails("{name: t, scenario: T9.9, parameters: {servo.gain: [1]}}", "scenario = T9.9");
  fails("{name: t, scenario: T2.1, seeds: [], parameters: {servo.gain: [1]}}", "seeds = []");
  fails("{name: 'a b', scenario: T2.1}", "name = a b");
  fails("{name: t, scenario: T2.1, timeout: -1}", "timeout = -1");
  fails("{name: t, scenario: T2.1, gates: {status: [done]}}", "gates.status[0] = done");
  fails("{name: t, scenario: T2.1, set: [\"servo.gian=1\"]}", "servo.gian");
  fails("{name: t, scenario: T2.1, parameters: {seed: [1, 2]}}", "seeds:");
  fails("{name: t, scenario: T2.1, parameters: {servo.gain: [1]}, zip: [{servo.gain: [1]}]}", "swept twice");
  fails("{name: t, scenario: T2.1, zip: [{servo.gain: [1, 2], servo.ramp: [1]}]}",
        "zip[0].servo.ramp = [1]: has 1 values but servo.gain has 2");
  fails("{name: t, scenario: T2.1\n", "test.yaml:");  // malformed YAML: line and column
  // Non-scalar keys (found by fuzz_sweep: yaml-cpp's bad-conversion exception escaped).
  fails("{name: t, scenario: T2.1, zip: [{[servo.gain]: [1, 2]}]}", "zip[0] = [servo.gain]: expected a plain key name");
  fails("{name: t, scenario: T2.1, parameters: {[servo.gain]: [1, 2]}}", "parameters = [servo.gain]");
  fails("{name: t, [scenario]: T2.1}", "expected a plain key name");
  // Negative control: the same files with the mistakes fixed load.
  CHECK_NOTHROW(ParseSweep("{name: t, scenario: T2.1, parameters: {servo.gain: [0.5, 1]}}", kFile));
  CHECK_NOTHROW(ParseSweep("{name: t, scenario: T2.1, zip: [{servo.gain: [1, 2], servo.ramp: [1, ~]}]}", kFile));
}

TEST_CASE("sweep size is bounded: a product beyond kMaxSweepCells is an error, not a hang", "[bench][sweep]") {
  // Three lists of 50, 50 and 41 values: 102500 cells (> 100000) from ~1 kB of YAML.
  auto list = [](int n) {
    std::string t = "[";
    for (int i = 0; i < n; ++i) t += (i ? ", " : "") + std::to_string(1 + i);
    return t + "]";
  };
  const std::string big = "{name: t, scenario: T2.1, seeds: " + list(41) +
                          ", parameters: {servo.gain: " + list(50) + ", servo.ramp: " + list(50) + "}}";
  CHECK_THROWS_WITH(ParseSweep(big, kFile, {}, false), Catch::Contains("parameters = 102500 cells") &&
                                                           Catch::Contains("limit of 100000"));
  // Saturating count: no wrap-around to a small number.
  SweepSpec huge;
  huge.scenarios = {"a"};
  huge.seeds = {1};
  for (int a = 0; a < 8; ++a) huge.axes.push_back({{"k" + std::to_string(a)}, std::vector<std::vector<std::optional<std::string>>>(1000)});
  CHECK(CountCells(huge) == SIZE_MAX);
  CHECK_THROWS_WITH(MakePlan(huge), Catch::Contains("(overflow) cells exceed the limit"));
  // Negative control: at the bound itself (50 x 50 x 40 = 100000) the plan is made.
  const std::string at = "{name: t, scenario: T2.1, seeds: " + list(40) +
                         ", parameters: {servo.gain: " + list(50) + ", servo.ramp: " + list(50) + "}}";
  const SweepSpec ok = ParseSweep(at, kFile, {}, false);
  CHECK(CountCells(ok) == kMaxSweepCells);
  CHECK(MakePlan(ok).cells.size() == kMaxSweepCells);
}

TEST_CASE("cells: cartesian order, readable unique ids, overrides", "[bench][sweep]") {
  const SweepSpec s = ParseSweep(kTwoAxes, kFile, {}, false);
  const SweepPlan p = MakePlan(s, {"stop.duration=1"});
  REQUIRE(p.cells.size() == 3 * 2 * 2);
  // First axis slowest, seed fastest.
  CHECK(p.cells[0].id == "T2.1_youngs_modulus=1e5_jacobian=exact_s1");
  CHECK(p.cells[1].id == "T2.1_youngs_modulus=1e5_jacobian=exact_s2");
  CHECK(p.cells[2].id == "T2.1_youngs_modulus=1e5_jacobian=paper_s1");
  CHECK(p.cells[11].id == "T2.1_youngs_modulus=1e7_jacobian=paper_s2");
  CHECK(p.cells[2].overrides ==
        std::vector<std::string>{"object.stiffness.youngs_modulus=1e5", "servo.jacobian=paper", "stop.duration=1"});
  std::set<std::string> ids;
  for (size_t k = 0; k < p.cells.size(); ++k) {
    CHECK(p.cells[k].index == k);
    CHECK(SanitizeId(p.cells[k].id) == p.cells[k].id);
    ids.insert(p.cells[k].id);
  }
  CHECK(ids.size() == p.cells.size());
  CHECK(MakePlan(s, {"stop.duration=1"}).cells == p.cells);  // deterministic
  // Sanitising: list values and odd characters give file-name-safe ids; collisions stay unique.
  CHECK(SanitizeId("T2.1_grasp=[0.1, 0, 0]_s1") == "T2.1_grasp=0.1-0-0_s1");
  const SweepPlan q = MakePlan(ParseSweep("{name: t, scenario: T2.1, parameters: {description: ['a/b', 'a:b']}}",
                                          kFile, {}, false));
  REQUIRE(q.cells.size() == 2);
  CHECK(q.cells[0].id != q.cells[1].id);
  // Same last key component twice: the full key path names the value.
  const SweepPlan r = MakePlan(ParseSweep("{name: t, scenario: T2.1, parameters: {lattice.nodes.0: [4], "
                                          "object.resolution.0: [9]}}", kFile, {}, false));
  CHECK(r.cells[0].id == "T2.1_lattice.nodes.0=4_object.resolution.0=9_s1");
}

TEST_CASE("shards: disjoint, union = all cells, deterministic, k mod N", "[bench][sweep]") {
  for (size_t cells : {1u, 7u, 12u}) {
    for (int n = 1; n <= 5; ++n) {
      std::vector<int> owner(cells, 0);
      for (int i = 1; i <= n; ++i) {
        const auto idx = ShardIndices(cells, i, n);
        CHECK(idx == ShardIndices(cells, i, n));
        for (size_t k : idx) {
          CHECK(static_cast<int>(k % n) == i - 1);
          ++owner[k];
        }
      }
      for (size_t k = 0; k < cells; ++k) CHECK(owner[k] == 1);
    }
  }
  CHECK(ParseShard("2/8") == std::pair<int, int>{2, 8});
  for (const char* bad : {"0/2", "3/2", "a/b", "2", "1/0", "1/2x"}) CHECK_THROWS_WITH(ParseShard(bad), Catch::Contains(bad));
}

TEST_CASE("merge of shard folders writes the unsharded table byte for byte", "[bench][sweep]") {
  const fs::path d = fs::temp_directory_path() / ("softbench_sweep_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const SweepPlan plan = MakePlan(ParseSweep(kTwoAxes, kFile, {}, false));
  std::vector<std::optional<nlohmann::json>> all(plan.cells.size());
  for (size_t k = 0; k < plan.cells.size(); ++k) {
    const bool ok = k % 3 != 0;
    all[k] = nlohmann::json{{"scenario", "T2.1"}, {"seed", plan.cells[k].seed}, {"status", ok ? "converged" : "stalled"},
                            {"message", ok ? "" : "no progress"}, {"steps", 100 + k},
                            {"shape_rmse_m", {{"initial", 0.05}, {"final", ok ? 0.002 : 0.03 + 0.001 * k}}},
                            {"estimate_rmse_m", {{"initial", 0.04}, {"final", nullptr}}},
                            {"time_to_threshold_s", ok ? nlohmann::json(1.5 + k) : nlohmann::json(nullptr)},
                            {"fps", {{"tracking", 500.0 + k}, {"servoing", 2000.0}, {"total", 400.0}}},
                            {"jacobian", "exact"}, {"wall_seconds", 3.0}};
  }
  // Full table, then 3 shard folders (cells + plan + own tables) and their merge.
  const size_t rows = WriteSweepTables((d / "full").string(), plan, all);
  CHECK(rows == plan.cells.size());
  std::vector<std::string> shards;
  for (int i = 1; i <= 3; ++i) {
    const fs::path sd = d / ("shard" + std::to_string(i));
    std::vector<std::optional<nlohmann::json>> mine(plan.cells.size());
    for (size_t k : ShardIndices(plan.cells.size(), i, 3)) {
      mine[k] = all[k];
      WriteFileAtomic((sd / plan.cells[k].id / "summary.json").string(), DumpJson(*all[k]));
    }
    WriteFileAtomic((sd / "sweep.plan.json").string(), DumpJson(plan.ToJson()));
    WriteSweepTables(sd.string(), plan, mine, std::to_string(i) + "/3");
    shards.push_back(sd.string());
  }
  CHECK(Slurp(d / "shard1" / "sweep.csv") != Slurp(d / "full" / "sweep.csv"));  // a shard alone is not the table
  CHECK(MergeSweeps((d / "merged").string(), shards, false) == 0);
  CHECK(Slurp(d / "merged" / "sweep.csv") == Slurp(d / "full" / "sweep.csv"));
  CHECK(fs::exists(d / "merged" / plan.cells[4].id / "summary.json"));  // cell folders copied
  const auto j = ReadJsonFile((d / "merged" / "sweep.json").string());
  CHECK(j["cells_done"] == plan.cells.size());
  CHECK(j["rows"][0]["success"] == false);
  CHECK(j["rows"][1]["success"] == true);
  // Merging into one of the shard folders works too.
  CHECK(MergeSweeps(shards[0], shards, false) == 0);
  CHECK(Slurp(d / "shard1" / "sweep.csv") == Slurp(d / "full" / "sweep.csv"));
  // Negative controls: a missing shard is reported, a different plan is refused.
  CHECK(MergeSweeps((d / "partial").string(), {shards[1], shards[2]}, false) == 1);
  CHECK(Slurp(d / "partial" / "sweep.csv") != Slurp(d / "full" / "sweep.csv"));
  const SweepPlan other = MakePlan(ParseSweep(kTwoAxes, kFile, {}, false), {"stop.duration=2"});
  WriteFileAtomic((d / "other" / "sweep.plan.json").string(), DumpJson(other.ToJson()));
  CHECK_THROWS_WITH(MergeSweeps((d / "m2").string(), {shards[1], (d / "other").string()}, false),
                    Catch::Contains("different sweep plan"));
  // The plan round-trips through JSON.
  const SweepPlan back = SweepPlan::FromJson(plan.ToJson(), "x");
  CHECK(back.cells == plan.cells);
  CHECK(back.keys == plan.keys);
  fs::remove_all(d);
}
