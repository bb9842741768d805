#include <catch2/catch.hpp>

#include <filesystem>

#include "softbench/bench/results_io.h"
#include "softbench/bench/suite.h"

using namespace sb::bench;
namespace fs = std::filesystem;

TEST_CASE("shipped suites load and reference existing scenarios", "[bench][suite]") {
  for (const char* name : {"ci", "paper"}) {
    INFO(name);
    const SuiteSpec s = LoadSuite(std::string(SOFTBENCH_ASSETS_DIR) + "/suites/" + name + ".yaml");
    CHECK(s.episodes.size() >= 18);
    for (const auto& e : s.episodes) CHECK(fs::exists(e.scenario));
  }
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
