// The perf kernels (perf.h): the timing function and the per-stage runs on the synthetic sheet.
// Real properties only (stage set, sizes, finiteness, errors); never a timing threshold.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "softbench/bench/perf.h"

using namespace sb::bench;

TEST_CASE("Median and Measure", "[perf]") {
  CHECK(Median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(Median({4.0, 1.0, 3.0, 2.0}) == 3.0);  // upper median
  CHECK(std::isnan(Median({})));
  int setups = 0, bodies = 0;
  const Timing t = Measure(5, [&] { ++bodies; }, [&] { ++setups; }, 2);
  CHECK(bodies == 7);
  CHECK(setups == 7);
  CHECK(t.reps == 5);
  CHECK(t.cpu_ms >= 0.0);
  CHECK(t.wall_ms >= 0.0);
  // Thread CPU excludes sleeping, wall does not (negative control for the two clocks).
  const Timing s = Measure(3, [] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }, {}, 0);
  CHECK(s.wall_ms >= 19.0);
  CHECK(s.cpu_ms < s.wall_ms);
  CHECK_THROWS_AS(Measure(0, [] {}), std::invalid_argument);
}

TEST_CASE("RunStages times every stage on the synthetic sheet", "[perf]") {
  StageSceneSpec spec;
  spec.object_points = 300;
  spec.lattice = {5, 4, 2};
  StageOptions o;
  o.reps = 1;
  o.reps_numeric = 1;
  const auto rows = RunStages(spec, o);
  std::set<std::string> names;
  for (const auto& r : rows) {
    names.insert(r.stage);
    INFO(r.stage << ": " << r.note);
    CHECK(std::isfinite(r.t.cpu_ms));
    CHECK(std::isfinite(r.t.wall_ms));
    CHECK(r.t.reps == 1);
    if (r.stage.rfind("jacobian_", 0) == 0) {
      // Status ok: the note is empty or only names the exact Jacobian's H_rr factorisation (a
      // non-ok status would come first: "singular", "not_converged", ...).
      const std::string first = r.note.substr(0, r.note.find(','));
      CHECK((first.empty() || first.rfind("supernodal", 0) == 0 || first.rfind("simplicial", 0) == 0 ||
             first.rfind("cholmod", 0) == 0 || first.rfind("dense", 0) == 0));
    }
  }
  // nn_grid / nn_kdtree: the same nearest-neighbour workload on the grid and on nanoflann.
  const std::vector<std::string> stages = {"filter",  "icp",       "correspondences", "nn_grid", "nn_kdtree",
                                           "nn_grid_batch",  // speed2: the same queries via NearestBatch
                                           "arap",    "tracking",  "control",         "servo_step"};
  for (const auto& s : stages) CHECK(names.count(s));
  for (const auto& j : StageJacobianNames()) CHECK(names.count("jacobian_" + j));
  CHECK(rows.size() == stages.size() + StageJacobianNames().size());
  // The tracker saw the sheet: the filter kept points and the frame was tracked.
  for (const auto& r : rows) {
    if (r.stage == "filter") CHECK(r.note.find("0 of") != 0);
    if (r.stage == "tracking") CHECK(r.note.rfind("ok", 0) == 0);
  }
  // Options select stages.
  o.tracking = false;
  o.servo = false;
  o.jacobians = {"exact_sp"};
  const auto only = RunStages(spec, o);
  REQUIRE(only.size() == 1);
  CHECK(only[0].stage == "jacobian_exact_sp");
}

TEST_CASE("RunStages rejects bad specs naming the field", "[perf]") {
  StageSceneSpec spec;
  spec.grippers = 5;
  CHECK_THROWS_WITH(RunStages(spec, {}), Catch::Contains("perf.grippers = 5"));
  spec = {};
  spec.lattice = {8, 1, 3};
  CHECK_THROWS_WITH(RunStages(spec, {}), Catch::Contains("perf.lattice[1] = 1"));
  StageOptions o;
  o.jacobians = {"exactt"};
  CHECK_THROWS_WITH(RunStages(StageSceneSpec{}, o), Catch::Contains("exactt"));
}
