#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "softbench/bench/scenario.h"
#include "softbench/common/object_kinds.h"

using namespace sb::bench;
namespace fs = std::filesystem;

namespace {
std::string Msg(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}
const char* kMinimal = R"(
name: mini
grippers:
  - {name: a, grasp: [-0.1, 0, 0]}
  - {name: b, grasp: [0.1, 0, 0]}
)";
}  // namespace

TEST_CASE("every shipped scenario parses, validates and round-trips", "[bench][scenario]") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(std::string(SOFTBENCH_ASSETS_DIR) + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    INFO(e.path());
    const Scenario s = LoadScenario(e.path().string());
    CHECK(s.name == e.path().stem().string());
    CHECK(!s.grippers.empty());
    // The resolved YAML loads back to the same scenario.
    const Scenario again = ParseScenario(ToYaml(s), "resolved");
    CHECK(again == s);
    ++n;
  }
  CHECK(n >= 18);
}

TEST_CASE("defaults fill every key of the resolved YAML", "[bench][scenario]") {
  const Scenario s = ParseScenario(kMinimal, "mini.yaml");
  const std::string y = ToYaml(s);
  for (const char* key : {"servo:", "gain:", "camera:", "intrinsics:", "noise:", "stop:", "threshold:", "planner:",
                          "lattice:", "table:", "sim:", "seed:"})
    CHECK(y.find(key) != std::string::npos);
  CHECK(s.servo.gain == Approx(0.1));
}

TEST_CASE("unknown key names the file and key path, with a did-you-mean", "[bench][scenario]") {
  const std::string m = Msg([] { ParseScenario(std::string(kMinimal) + "servo: {gian: 0.5}\n", "x.yaml"); });
  CHECK_THAT(m, Catch::Contains("x.yaml"));
  CHECK_THAT(m, Catch::Contains("servo.gian"));
  CHECK_THAT(m, Catch::Contains("did you mean 'servo.gain'"));
  const std::string top = Msg([] { ParseScenario(std::string(kMinimal) + "camra: {}\n", "x.yaml"); });
  CHECK_THAT(top, Catch::Contains("did you mean 'camera'"));
  const std::string nested = Msg([] {
    ParseScenario("grippers:\n  - {name: a, grasp: [0,0,0], raduis: 0.1}\n", "x.yaml");
  });
  CHECK_THAT(nested, Catch::Contains("grippers[0].raduis"));
  CHECK_THAT(nested, Catch::Contains("grippers[0].radius"));
}

TEST_CASE("wrong types name the key and the value", "[bench][scenario]") {
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "servo: {gain: fast}\n", "x.yaml"); }),
             Catch::Contains("servo.gain = fast: expected a finite number"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "lattice: {nodes: [8, 8]}\n", "x.yaml"); }),
             Catch::Contains("lattice.nodes = [8, 8]: expected a list of 3 values"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "seed: 1.5\n", "x.yaml"); }),
             Catch::Contains("seed = 1.5: expected an integer"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "table: {enabled: maybe}\n", "x.yaml"); }),
             Catch::Contains("table.enabled = maybe"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "servo: 3\n", "x.yaml"); }),
             Catch::Contains("servo = 3: expected a mapping"));
}

TEST_CASE("out-of-range values name the key, the value and the range", "[bench][scenario]") {
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "servo: {gain: -0.1}\n", "x.yaml"); }),
             Catch::Contains("x.yaml: servo.gain = -0.1: must be in (0, 100]"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "lattice: {nodes: [8, 1, 3]}\n", "x.yaml"); }),
             Catch::Contains("lattice.nodes[1] = 1: must be in [2, 100]"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "object: {kind: jelly}\n", "x.yaml"); }),
             Catch::Contains("object.kind = jelly: must be one of"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "object: {stiffness: {poisson: 0.5}}\n", "x.yaml"); }),
             Catch::Contains("object.stiffness.poisson = 0.5"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "camera: {noise: {dropout: 2}}\n", "x.yaml"); }),
             Catch::Contains("camera.noise.dropout = 2"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "sim: {control_rate: 0}\n", "x.yaml"); }),
             Catch::Contains("sim.control_rate = 0"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "stop: {threshold: 0}\n", "x.yaml"); }),
             Catch::Contains("stop.threshold = 0"));
}

TEST_CASE("cross-field rules", "[bench][scenario]") {
  CHECK_THAT(Msg([] { ParseScenario("name: x\n", "x.yaml"); }), Catch::Contains("grippers"));
  CHECK_THAT(Msg([] {
               ParseScenario(std::string(kMinimal) + "servo: {region: {kind: sections, of: 5, sections: [2, 6]}}\n",
                             "x.yaml");
             }),
             Catch::Contains("servo.region.sections[1] = 6"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "camera: {eye: [0,0,1], target: [0,0,1]}\n", "x.yaml"); }),
             Catch::Contains("camera.target"));
  CHECK_THAT(Msg([] {
               ParseScenario(std::string(kMinimal) + "camera: {intrinsics: {near: 2, far: 1}}\n", "x.yaml");
             }),
             Catch::Contains("camera.intrinsics.near = 2"));
  CHECK_THAT(Msg([] { ParseScenario(std::string(kMinimal) + "planner: {mode: targets}\n", "x.yaml"); }),
             Catch::Contains("planner.targets"));
}

TEST_CASE("malformed YAML gives line and column", "[bench][scenario]") {
  const std::string m = Msg([] { ParseScenario("name: x\nservo: {gain: 0.5\nseed: 3\n", "bad.yaml"); });
  CHECK_THAT(m, Catch::Matches("bad\\.yaml:[0-9]+:[0-9]+: malformed YAML.*"));
  CHECK_THAT(Msg([] { LoadScenario("/nonexistent/x.yaml"); }), Catch::Contains("cannot open"));
}

TEST_CASE("set overrides apply, are typed by the schema and validated", "[bench][scenario]") {
  const Scenario s = ParseScenario(kMinimal, "m.yaml",
                                   {ParseOverride("servo.gain=0.5"), ParseOverride("lattice.nodes=[4,4,2]"),
                                    ParseOverride("grippers[1].radius=0.03"), ParseOverride("table.enabled=true"),
                                    ParseOverride("seed=7"), ParseOverride("name=123")});
  CHECK(s.servo.gain == 0.5);
  CHECK(s.lattice.nodes == std::array<int, 3>{4, 4, 2});
  CHECK(s.grippers[1].radius == 0.03);
  CHECK(s.table.enabled);
  CHECK(s.seed == 7u);
  CHECK(s.name == "123");  // a string field keeps "123" as text
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("servo.gain=abc")}); }),
             Catch::Contains("servo.gain = abc"));
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("servo.gian=1")}); }),
             Catch::Contains("did you mean 'servo.gain'"));
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("grippers[5].radius=1")}); }),
             Catch::Contains("out of range"));
  CHECK_THROWS_AS(ParseOverride("servo.gain"), std::invalid_argument);
}

TEST_CASE("edit distance", "[bench][scenario]") {
  CHECK(EditDistance("gain", "gain") == 0);
  CHECK(EditDistance("gian", "gain") == 2);
  CHECK(EditDistance("", "abc") == 3);
  CHECK(EditDistance("kitten", "sitting") == 3);
}

TEST_CASE("tracking keys: null = the preset, values typed and range-checked, round-trip", "[bench][scenario]") {
  const Scenario s = ParseScenario(kMinimal, "mini.yaml");
  CHECK_FALSE(s.tracking.fit.gamma_matched.has_value());  // null: the weights preset decides
  CHECK_FALSE(s.tracking.recovery.enabled.has_value());
  const std::string y = ToYaml(s);
  for (const char* key : {"fit:", "gamma_matched: ~", "icp:", "correspondences:", "recovery:", "settle_motion: ~"})
    CHECK(y.find(key) != std::string::npos);
  const Scenario o = ParseScenario(kMinimal, "mini.yaml",
                                   {ParseOverride("tracking.fit.gamma_matched=0.5"),
                                    ParseOverride("tracking.icp.metric=point_to_point"),
                                    ParseOverride("tracking.recovery.enabled=false"),
                                    ParseOverride("tracking.correspondences.max_distance=0.02")});
  CHECK(o.tracking.fit.gamma_matched == 0.5);
  CHECK(o.tracking.icp.metric == std::string("point_to_point"));
  CHECK(o.tracking.recovery.enabled == false);
  CHECK(o.tracking.correspondences.max_distance == 0.02);
  CHECK(ParseScenario(ToYaml(o), "resolved") == o);
  CHECK_FALSE(o == s);  // negative control: the overrides are not ignored
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("tracking.fit.gamma_matched=-1")}); }),
             Catch::Contains("tracking.fit.gamma_matched = -1"));
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("tracking.icp.metric=p2p")}); }),
             Catch::Contains("point_to_plane, point_to_point"));
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("tracking.recovery.max_frame=3")}); }),
             Catch::Contains("did you mean 'tracking.recovery.max_frames'"));
  CHECK_THAT(Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("servo.sim_settle_max_time=0")}); }),
             Catch::Contains("servo.sim_settle_max_time = 0"));
}

TEST_CASE("object kinds: the parser accepts exactly the registered kinds", "[bench][scenario]") {
  for (const auto& k : sb::ObjectKindNames())
    CHECK(ParseScenario(kMinimal, "m.yaml", {ParseOverride("object.kind=" + k)}).object.kind == k);
  const std::string m = Msg([] { ParseScenario(kMinimal, "m.yaml", {ParseOverride("object.kind=jelly")}); });
  CHECK_THAT(m, Catch::Contains("object.kind = jelly"));
  for (const auto& k : sb::ObjectKindNames()) CHECK_THAT(m, Catch::Contains(k));  // the message lists the registry
}
