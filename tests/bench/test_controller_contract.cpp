// The Controller interface contract (controller/api/include/softbench/controller/controller.h),
// checked on real short episodes: the call order and phases, what a controller is given, the
// twists reaching the grippers, and containment of controllers that misbehave (exceptions,
// NaN, the wrong number of twists): status `error` naming the controller, no NaN written.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "softbench/bench/episode.h"
#include "softbench/bench/scenario.h"
#include "softbench/controller/controller.h"

using namespace sb;
using namespace sb::bench;

namespace {

// A 2-gripper sheet episode of a few seconds (the smoke sweep's coarse settings).
Scenario Short(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"stop.duration=1",
                                   "object.surface_samples=300",
                                   "sim.dt=0.016666666666666666",
                                   "object.resolution=[7, 5, 2]",
                                   "desired_path.segments.0.duration=0.5",
                                   "initial_path.segments.0.duration=0.5",
                                   "desired_path.settle=0.2",
                                   "initial_path.settle=0.2"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(ParseOverride(s));
  return LoadScenario(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios/T2.1.yaml", ov);
}

std::string Dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / ("softbench-contract-" + tag + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

EpisodeOptions Quiet() {
  EpisodeOptions eo;
  eo.plots = false;
  eo.figures = false;
  return eo;
}

// Records every call; its servo command is a constant twist (or whatever `act` returns).
struct Recorder : ctrl::Controller {
  std::vector<std::string>* log;
  std::function<ctrl::Action(double)> act;
  ctrl::EpisodeInfo info;
  explicit Recorder(std::vector<std::string>* l) : log(l) {}
  void Begin(const ctrl::EpisodeInfo& i) override {
    info = i;
    log->push_back("begin");
  }
  void OnGrasp(const ctrl::Grasp& g) override { log->push_back(g.regrasp ? "regrasp" : "grasp"); }
  ctrl::Report Observe(const ctrl::Observation& f) override {
    log->push_back("observe:" + f.phase);
    ctrl::Report r;
    r.diagnostics.Set("my_points", f.cloud ? f.cloud->Size() : -1);
    return r;
  }
  void OnDesiredShape() override { log->push_back("desired_shape"); }
  void OnServoStart() override { log->push_back("servo_start"); }
  ctrl::Action Act(double t) override {
    log->push_back("act");
    if (act) return act(t);
    ctrl::Action a;
    a.twists.assign(info.num_grippers, Twist{});
    a.twists[0].v = Vec3(0.001, 0, 0);
    a.twists[0].w = Vec3(0, 0, 0.01);
    return a;
  }
};

}  // namespace

TEST_CASE("controller contract: call order, phases, inputs and the twists that reach the grippers", "[bench][controller]") {
  std::vector<std::string> log;
  auto c = std::make_unique<Recorder>(&log);
  Recorder* rec = c.get();
  const std::string dir = Dir("order");
  const nlohmann::json j = RunEpisode(Short(), dir, Quiet(), std::move(c));
  INFO(j.dump(2));
  CHECK(j["status"] != "error");
  REQUIRE(log.size() > 10);
  CHECK(log[0] == "begin");
  CHECK(log[1] == "grasp");
  // Every phase arrives in order; Act only after servo_start, each Act followed by one Observe.
  std::vector<std::string> phases;
  size_t desired = 0, start = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    if (log[i].rfind("observe:", 0) == 0 && (phases.empty() || phases.back() != log[i].substr(8)))
      phases.push_back(log[i].substr(8));
    if (log[i] == "desired_shape") desired = i;
    if (log[i] == "servo_start") start = i;
  }
  CHECK(phases == std::vector<std::string>{"grasp", "desired", "desired_settle", "initial", "initial_settle", "servo"});
  REQUIRE(desired > 0);
  REQUIRE(start > desired);
  CHECK(log[desired - 1] == "observe:desired_settle");
  for (size_t i = 0; i < start; ++i) CHECK(log[i] != "act");
  int acts = 0;
  for (size_t i = start + 1; i < log.size(); ++i) {
    if (log[i] == "act") {
      ++acts;
      REQUIRE(i + 1 < log.size());
      CHECK(log[i + 1] == "observe:servo");
    }
  }
  CHECK(acts == j["steps"].get<int>());
  // What it was given: the rest cloud, the scored region, two grippers, the task's mask.
  CHECK(rec->info.rest_cloud.cols() == 300);
  CHECK(!rec->info.region.empty());
  CHECK(rec->info.num_grippers == 2);
  CHECK(rec->info.dt == Approx(1.0 / 30));
  // steps.csv: the commanded twist columns hold what Act returned; diagnostics become columns.
  const std::string csv = Read(dir + "/steps.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  CHECK(header.find("g0_vx") != std::string::npos);
  CHECK(header.find("g1_wz") != std::string::npos);
  CHECK(header.find("my_points") != std::string::npos);
  CHECK(csv.find(",servo,") != std::string::npos);
  CHECK(csv.find("0.001,0,0,0,0,0.01") != std::string::npos);  // g0 v x, w z as commanded
  CHECK(csv.find("nan") == std::string::npos);
  CHECK(j["controller"] == "arap");  // the scenario's name; the object came from the caller
  std::filesystem::remove_all(dir);
}

TEST_CASE("controller contract: the task's action mask zeroes forbidden twist components", "[bench][controller]") {
  std::vector<std::string> log;
  auto c = std::make_unique<Recorder>(&log);
  const std::string dir = Dir("mask");
  const nlohmann::json j = RunEpisode(Short({"servo.action_mask=translation"}), dir, Quiet(), std::move(c));
  CHECK(j["status"] != "error");
  const std::string csv = Read(dir + "/steps.csv");
  CHECK(csv.find("0.001,0,0,0,0,0.01") == std::string::npos);  // the rotation never reached the gripper
  CHECK(csv.find("0.001,0,0,0,0,0,") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("controller contract: misbehaving controllers end the episode as error, nothing non-finite written",
          "[bench][controller]") {
  struct Case {
    const char* name;
    std::function<ctrl::Action(double)> act;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"nan",
       [](double) {
         ctrl::Action a;
         a.twists.assign(2, Twist{});
         a.twists[1].v.x() = NAN;
         return a;
       },
       "non-finite twist for gripper 1 (right)"},
      {"inf",
       [](double) {
         ctrl::Action a;
         a.twists.assign(2, Twist{});
         a.twists[0].w.z() = INFINITY;
         return a;
       },
       "non-finite twist for gripper 0 (left)"},
      {"count",
       [](double) {
         ctrl::Action a;
         a.twists.assign(1, Twist{});
         return a;
       },
       "returned 1 twists for 2 grippers"},
      {"throws",
       [](double t) -> ctrl::Action {
         if (t > 0.1) throw std::runtime_error("boom at act");
         ctrl::Action a;
         a.twists.assign(2, Twist{});
         return a;
       },
       "boom at act"},
  };
  for (const auto& k : cases) {
    SECTION(k.name) {
      std::vector<std::string> log;
      auto c = std::make_unique<Recorder>(&log);
      c->act = k.act;
      const std::string dir = Dir(k.name);
      const nlohmann::json j = RunEpisode(Short(), dir, Quiet(), std::move(c));
      INFO(j.dump(2));
      CHECK(j["status"] == "error");
      const std::string msg = j["message"].get<std::string>();
      CHECK_THAT(msg, Catch::Contains("controller 'arap'") && Catch::Contains(k.message));
      // Everything written so far is kept, and nothing non-finite reached a file.
      const std::string csv = Read(dir + "/steps.csv");
      CHECK(csv.find(",desired,") != std::string::npos);
      CHECK(csv.find("nan") == std::string::npos);
      CHECK(csv.find("inf") == std::string::npos);
      CHECK(Read(dir + "/summary.json").find("NaN") == std::string::npos);
      std::filesystem::remove_all(dir);
    }
  }
}

TEST_CASE("controller contract: an exception in Observe names the controller", "[bench][controller]") {
  struct Thrower : Recorder {
    using Recorder::Recorder;
    ctrl::Report Observe(const ctrl::Observation& f) override {
      if (f.phase == "desired") throw std::runtime_error("lost my marbles");
      return Recorder::Observe(f);
    }
  };
  std::vector<std::string> log;
  const std::string dir = Dir("observe");
  const nlohmann::json j = RunEpisode(Short(), dir, Quiet(), std::make_unique<Thrower>(&log));
  CHECK(j["status"] == "error");
  CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("lost my marbles"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("scoring: a controller that stops at once is held still and judged on the true shape", "[bench][controller]") {
  std::vector<std::string> log;
  auto c = std::make_unique<Recorder>(&log);
  c->act = [](double) {
    ctrl::Action a;
    a.twists.assign(2, Twist{});
    a.done = true;
    a.reason = "tired";
    return a;
  };
  const std::string dir = Dir("done");
  const nlohmann::json j = RunEpisode(Short({"stop.duration=3"}), dir, Quiet(), std::move(c));
  INFO(j.dump(2));
  // The initial shape is ~50 mm from the goal: never below 5 mm, so not converged.
  CHECK(j["status"] == "stalled");
  CHECK_THAT(j["message"].get<std::string>(), Catch::Contains("controller stopped: tired"));
  CHECK(j["controller_stop"]["time_s"].get<double>() == 0.0);
  CHECK(j["time_to_converged_s"].is_null());
  int acts = 0;
  for (const auto& s : log) acts += s == "act";
  CHECK(acts == 1);  // asked once, then held for stop.hold
  CHECK(j["steps"].get<int>() == 30);
  CHECK(Read(dir + "/steps.csv").find(",servo_hold,") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("scoring: convergence needs the true RMSE held below the threshold for stop.hold", "[bench][controller]") {
  // A threshold above the initial error: the first servo frame already crosses it, and the
  // episode converges only once stop.hold has passed (negative control: hold 0 converges at once).
  std::vector<std::string> log;
  auto still = [] {
    auto c = std::make_unique<Recorder>(nullptr);
    c->act = [](double) {
      ctrl::Action a;
      a.twists.assign(2, Twist{});
      return a;
    };
    return c;
  };
  for (const auto& [hold, steps] : std::vector<std::pair<std::string, int>>{{"1", 30}, {"0", 0}, {"0.5", 15}}) {
    auto c = still();
    c->log = &log;
    const std::string dir = Dir("hold" + hold);
    const nlohmann::json j =
        RunEpisode(Short({"stop.threshold=0.5", "planner.switch_threshold=0.5", "stop.hold=" + hold, "stop.duration=3"}),
                   dir, Quiet(), std::move(c));
    INFO(hold << ": " << j.dump(2));
    CHECK(j["status"] == "converged");
    CHECK(j["time_to_threshold_s"].get<double>() == 0.0);
    CHECK(j["time_to_converged_s"].get<double>() == 0.0);
    CHECK(j["steps"].get<int>() == steps);
    std::filesystem::remove_all(dir);
  }
}

TEST_CASE("Env: the same seed gives the same observations, another seed others", "[bench][controller]") {
  auto run = [](unsigned seed) {
    Scenario s = Short();
    s.seed = seed;
    Env env(s);
    std::vector<EnvStep> out;
    out.push_back(env.Reset());
    std::vector<Twist> tw(2);
    tw[0].v = Vec3(0.01, 0, 0);
    for (int i = 0; i < 5; ++i) out.push_back(env.Step(tw));
    CHECK_THROWS_AS(env.Step(std::vector<Twist>(1)), std::invalid_argument);
    env.Close();
    return out;
  };
  const auto a = run(7), b = run(7), c = run(8);
  REQUIRE(a.size() == b.size());
  CHECK(a[0].obs.phase == "initial_settle");
  CHECK(a.back().obs.phase == "servo");
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].obs.time == b[i].obs.time);
    REQUIRE(a[i].obs.cloud.cols() == b[i].obs.cloud.cols());
    CHECK(a[i].obs.cloud == b[i].obs.cloud);
    CHECK(a[i].obs.depth == b[i].obs.depth);
    CHECK(a[i].shape_rmse_m == b[i].shape_rmse_m);
    CHECK(a[i].obs.X_WG[0].matrix() == b[i].obs.X_WG[0].matrix());
    differs = differs || a[i].obs.cloud.cols() != c[i].obs.cloud.cols() || a[i].obs.depth != c[i].obs.depth;
  }
  CHECK(differs);  // negative control: the seed reaches the camera noise
  // The twist moved gripper 0 by 0.01 m/s for 5 frames.
  CHECK((a.back().obs.X_WG[0].translation() - a[0].obs.X_WG[0].translation()).x() == Approx(0.05 / 30).margin(1e-9));
}

TEST_CASE("a gripper that grasps no node is a configuration error naming the key, not an episode", "[bench][controller]") {
  const std::string dir = Dir("nonode");
  CHECK_THROWS_WITH(RunEpisode(Short({"grippers.0.radius=0.0001"}), dir, Quiet()),
                    Catch::Contains("radius") && Catch::Contains("grasps no node"));
  // Control: the same scenario with the shipped radius runs.
  CHECK(RunEpisode(Short({"stop.duration=0.1"}), dir + "-ok", Quiet())["status"] != "error");
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir + "-ok");
}
