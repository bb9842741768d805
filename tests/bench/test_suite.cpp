#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "softbench/bench/results_io.h"
#include "softbench/bench/scenario.h"
#include "softbench/bench/suite.h"

using namespace sb::bench;
namespace fs = std::filesystem;

TEST_CASE("shipped suites load and reference existing scenarios", "[bench][suite]") {
  for (const char* name : {"ci", "paper", "paper-protocol"}) {
    INFO(name);
    const SuiteSpec s = LoadSuite(std::string(SOFTBENCH_ASSETS_DIR) + "/suites/" + name + ".yaml");
    CHECK(s.episodes.size() >= 18);
    for (const auto& e : s.episodes) CHECK(fs::exists(e.scenario));
  }
}

TEST_CASE("paper-protocol: the paper's gains and the time-cap rule on every episode", "[bench][suite]") {
  const SuiteSpec s = LoadSuite(std::string(SOFTBENCH_ASSETS_DIR) + "/suites/paper-protocol.yaml");
  int paper = 0, exact = 0, centred = 0;
  for (const auto& e : s.episodes) {
    INFO(e.name);
    std::vector<Override> ov;
    for (const auto& x : s.set) ov.push_back(ParseOverride(x));
    for (const auto& x : e.set) ov.push_back(ParseOverride(x));
    const Scenario sc = LoadScenario(e.scenario, ov);
    // k_p 0.1 for full shape servoing, 0.05 for partial (a servoed region smaller than the lattice).
    CHECK(sc.servo.gain == Approx(sc.servo.region.kind == "full" ? 0.1 : 0.05));
    // stop.duration = ramp + 5 / k_p (the rule stated in the suite file).
    CHECK(sc.stop.duration == Approx(sc.servo.ramp + 5.0 / sc.servo.gain));
    CHECK(sc.sim.control_rate == 30.0);
    paper += sc.servo.jacobian == "paper";
    exact += sc.servo.jacobian == "exact";
    centred += sc.servo.jacobian == "paper-centred";
  }
  // Every task with the three Jacobians side by side.
  CHECK(paper == exact);
  CHECK(centred == paper);
  CHECK(paper >= 16);
}

TEST_CASE("gates: status and final error", "[bench][suite]") {
  GateSpec g;  // converged, ≤ 5 mm or ≥ 90 %
  nlohmann::json s = {{"status", "converged"}, {"shape_rmse_m", {{"initial", 0.05}, {"final", 0.004}}}};
  CHECK(CheckGate(g, s).empty());
  s["shape_rmse_m"]["final"] = 0.008;  // 84 % reduction, > 5 mm
  CHECK(!CheckGate(g, s).empty());
  s["shape_rmse_m"]["initial"] = 0.1;  // 92 %
  CHECK(CheckGate(g, s).empty());
  s["status"] = "stalled";
  CHECK_THAT(CheckGate(g, s), Catch::Contains("status stalled"));
  s["shape_rmse_m"]["final"] = nullptr;  // a missing number never passes an accuracy gate
  s["status"] = "converged";
  CHECK(!CheckGate(g, s).empty());
  GateSpec must_fail;
  must_fail.expect_failure = true;
  s["status"] = "stalled";
  CHECK(CheckGate(must_fail, s).empty());  // failed as expected
  s["status"] = "converged";
  s["shape_rmse_m"] = {{"initial", 0.05}, {"final", 0.012}};  // "converged" on the tracker, wrong in truth
  CHECK(CheckGate(must_fail, s).empty());
  s["shape_rmse_m"]["final"] = 0.002;
  CHECK(!CheckGate(must_fail, s).empty());
  s["status"] = "error";
  CHECK(!CheckGate(must_fail, s).empty());
}

TEST_CASE("suite summary files are written and parse", "[bench][suite]") {
  const fs::path d = fs::temp_directory_path() / ("softbench_suite_" + std::to_string(::getpid()));
  fs::remove_all(d);
  std::vector<nlohmann::json> eps = {
      {{"task", "A"}, {"seed", 1}, {"status", "converged"}, {"shape_rmse_m", {{"initial", 0.05}, {"final", 0.001}}},
       {"fps", {{"tracking", 100.0}, {"servoing", NAN}, {"total", 90.0}}}},
      {{"task", "B"}, {"seed", 1}, {"status", "error"}}};
  const bool ok = WriteSuiteSummary(d.string(), "t", eps, {"", "status error"});
  CHECK(!ok);
  const auto j = ReadJsonFile((d / "summary.json").string());
  CHECK(j["gates"]["passed"] == false);
  CHECK(j["gates"]["failures"].size() == 1);
  CHECK(j["episodes"].size() == 2);
  CHECK(j["episodes"][0]["fps"]["servoing"].is_null());
  CHECK(fs::exists(d / "summary.md"));
  CHECK(fs::exists(d / "summary.csv"));
  fs::remove_all(d);
}

namespace {
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("softbench_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};
void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}
std::string What(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("an incomplete suite is never passed", "[bench][suite]") {
  TempDir d("suite_incomplete");
  const std::vector<nlohmann::json> one = {{{"task", "A"}, {"seed", 1}, {"status", "converged"}}};
  SuiteProgress p;
  p.planned = 3;
  p.missing = {"B", "C"};
  p.interrupted = true;
  CHECK_FALSE(WriteSuiteSummary(d.path.string(), "t", one, {""}, p));
  const auto j = ReadJsonFile((d.path / "summary.json").string());
  CHECK(j["gates"]["passed"] == false);
  CHECK(j["complete"] == false);
  CHECK(j["episodes_planned"] == 3);
  CHECK(j["episodes_finished"] == 1);
  CHECK(j["episodes_missing"] == nlohmann::json({"B", "C"}));
  std::ifstream md(d.path / "summary.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK(text.find("INCOMPLETE") != std::string::npos);
  CHECK(text.find("**passed**") == std::string::npos);
  CHECK(text.find("2 missing") != std::string::npos);
  // Negative control: every planned episode finished and passed.
  SuiteProgress all;
  all.planned = 1;
  CHECK(WriteSuiteSummary(d.path.string(), "t", one, {""}, all));
  CHECK(ReadJsonFile((d.path / "summary.json").string())["gates"]["passed"] == true);
}

TEST_CASE("a suite validates every episode before running any", "[bench][suite]") {
  TempDir d("suite_validate");
  const fs::path f = d.path / "s.yaml";
  WriteText(f, "name: s\nepisodes:\n  - {scenario: T2.1}\n  - {scenario: T2.2}\n"
               "  - {scenario: T2.3, set: [\"stop.duration=1\", \"servo.gain=-1\"]}\n");
  const SuiteSpec spec = LoadSuite(f.string());  // syntax only: the bad value is in a valid override
  const std::string m = What([&] { PlanSuite(spec); });
  INFO(m);
  CHECK(m.find("episodes[2]") != std::string::npos);
  CHECK(m.find("episodes[2].set[1] servo.gain=-1") != std::string::npos);
  CHECK(m.find("-1") != std::string::npos);
  // A CLI override is attributed to --set, not to the suite file.
  WriteText(f, "name: s\nepisodes:\n  - {scenario: T2.1}\n  - {scenario: T2.2}\n");
  const SuiteSpec ok = LoadSuite(f.string());
  const std::string c = What([&] { PlanSuite(ok, {"stop.duration=-3"}); });
  INFO(c);
  CHECK(c.rfind(f.string() + ": episodes[0]", 0) == 0);
  CHECK(c.find("--set stop.duration=-3") != std::string::npos);
  // Negative control: valid overrides plan every episode, with its resolved scenario.
  const auto cells = PlanSuite(ok, {"servo.gain=0.25"});
  REQUIRE(cells.size() == 2);
  CHECK(cells[1].job.id == "T2.2");
  CHECK(cells[1].job.requested_yaml.find("gain: 0.25") != std::string::npos);
}

TEST_CASE("suite scenario paths are relative to the suite file", "[bench][suite]") {
  TempDir d("suite_relative");
  fs::copy_file(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T2.1.yaml", d.path / "mine.yaml");
  fs::create_directories(d.path / "sub");
  WriteText(d.path / "sub" / "s.yaml", "name: s\nepisodes:\n  - {scenario: ../mine.yaml, name: a}\n  - {scenario: T2.2}\n");
  const SuiteSpec s = LoadSuite((d.path / "sub" / "s.yaml").string());
  CHECK(fs::equivalent(s.episodes[0].scenario, d.path / "mine.yaml"));
  CHECK(fs::path(s.episodes[1].scenario).filename() == "T2.2.yaml");  // shipped names still resolve
}

TEST_CASE("suite --resume refuses episodes run with other settings", "[bench][suite]") {
  TempDir d("suite_resume");
  const fs::path f = d.path / "s.yaml";
  WriteText(f, "name: s\nepisodes:\n  - {scenario: T2.1}\n");
  const SuiteSpec spec = LoadSuite(f.string());
  const fs::path out = d.path / "out";
  const auto earlier = PlanSuite(spec, {"servo.gain=0.3"});
  WriteText(out / "T2.1" / "summary.json", "{\"status\": \"converged\"}");
  WriteText(out / "T2.1" / kRequestedScenarioFile, earlier[0].job.requested_yaml);
  CHECK_NOTHROW(CheckResumable(earlier, out.string()));  // same settings: resumable
  const std::string m = What([&] { CheckResumable(PlanSuite(spec, {"servo.gain=0.7"}), out.string()); });
  INFO(m);
  CHECK(m.find("first differing key servo.gain (now 0.7, earlier 0.3)") != std::string::npos);
  fs::remove(out / "T2.1" / kRequestedScenarioFile);
  CHECK(What([&] { CheckResumable(earlier, out.string()); }).find("holds no scenario.requested.yaml") != std::string::npos);
}
