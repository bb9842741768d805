// Bad input: one table of malformed / unknown / wrong-typed / out-of-range /
// contradictory inputs, one row per case, for every numeric parameter family of a scenario
// and for suites. Each row must throw std::invalid_argument whose message names the file,
// the key path and the bad value (the row's `want` substrings). The number of inputs tried
// is printed.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include <map>

#include <fmt/format.h>

#include "softbench/bench/scenario.h"
#include "softbench/bench/suite.h"

using namespace sb::bench;
namespace fs = std::filesystem;

namespace {

// A valid scenario the rows perturb: a 0.7 m rope held at both ends.
const char* kBase = R"(name: base
object: {kind: rope, size: [0.7, 0.01, 0.01]}
grippers:
  - {name: a, grasp: [-0.35, 0, 0]}
  - {name: b, grasp: [0.35, 0, 0]}
desired_path:
  segments:
    - duration: 1.0
      grippers:
        - {translate: [0.05, 0, 0]}
initial_path:
  segments:
    - duration: 2.0
)";

struct Row {
  const char* family;
  std::string yaml;                 ///< appended to kBase ("" = none); a full text when `replace`
  std::vector<std::string> set;     ///< --set overrides
  std::vector<std::string> want;    ///< substrings the message must contain
  bool replace = false;
};

std::string Message(const Row& r) {
  std::vector<Override> ov;
  for (const auto& s : r.set) ov.push_back(ParseOverride(s));
  try {
    ParseScenario(r.replace ? r.yaml : std::string(kBase) + r.yaml, "bad.yaml", ov);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}

Row S(const char* family, std::string set, std::vector<std::string> want) {
  return {family, "", {std::move(set)}, std::move(want)};
}
Row Y(const char* family, std::string yaml, std::vector<std::string> want) {
  return {family, std::move(yaml), {}, std::move(want)};
}

std::vector<Row> Rows() {
  return {
      // --- malformed YAML: file:line:col --------------------------------------------------
      {"malformed", "name: x\nservo: {gain: 0.5\nseed: 3\n", {}, {"bad.yaml:", "malformed YAML"}, true},
      {"malformed", "grippers: [a, b\n", {}, {"bad.yaml:2:", "malformed YAML"}, true},
      {"malformed", "name: x\n  seed: 1\n bad\n", {}, {"bad.yaml:", "malformed YAML"}, true},
      {"malformed", "seed: 1\n- a\n", {}, {"bad.yaml:", "malformed YAML"}, true},
      {"malformed", "name: a\nname: b\n", {}, {"bad.yaml", "duplicate key 'name'"}, true},
      {"malformed", std::string(kBase) + "object: {kind: cloth}\n", {}, {"bad.yaml", "duplicate key 'object'"}, true},
      {"malformed", std::string(kBase) + "[camera]: {}\n", {}, {"bad.yaml", "a key must be a plain name"}, true},
      {"malformed", "a: &x 1\nb: *y\n", {}, {"bad.yaml:", "malformed YAML"}, true},
      {"malformed", "[1, 2]\n", {}, {"bad.yaml", "<root>", "expected a mapping"}, true},
      {"malformed", "{? [1, 2] : 3}\n", {}, {"bad.yaml"}, true},
      {"malformed", "", {"servo.gain=[1,"}, {"servo.gain", "not valid YAML"}},
      // --- unknown keys, with did-you-mean ---------------------------------------------
      Y("unknown", "servo: {gian: 0.5}\n", {"unknown key 'servo.gian'", "did you mean 'servo.gain'"}),
      Y("unknown", "camra: {}\n", {"unknown key 'camra'", "did you mean 'camera'"}),
      S("unknown", "object.stifness={}", {"object.stifness", "did you mean 'object.stiffness'"}),
      Y("unknown", "stop: {treshold: 0.1}\n", {"stop.treshold", "stop.threshold"}),
      Y("unknown", "camera: {intrinsics: {fz: 3}}\n", {"camera.intrinsics.fz"}),
      S("unknown", "sim.dtt=0.01", {"sim.dtt", "did you mean 'sim.dt'"}),
      S("unknown", "grippers[0].raduis=0.1", {"grippers[0].raduis", "grippers[0].radius"}),
      S("unknown", "zzzzzz=1", {"unknown key 'zzzzzz'", "known keys here"}),
      // --- wrong types -----------------------------------------------------------------
      S("type", "servo.gain=fast", {"servo.gain = fast", "expected a finite number"}),
      S("type", "servo.gain=.nan", {"servo.gain = .nan", "finite"}),
      S("type", "stop.duration=.inf", {"stop.duration = .inf", "finite"}),
      S("type", "seed=1.5", {"seed = 1.5", "expected an integer"}),
      S("type", "seed=-1", {"seed = -1", "integer out of range"}),
      S("type", "seed=99999999999999999999", {"seed = 99999999999999999999", "integer"}),
      S("type", "lattice.nodes=[8,8]", {"lattice.nodes = [8, 8]", "expected a list of 3 values"}),
      S("type", "lattice.nodes=8", {"lattice.nodes = 8", "list of 3"}),
      S("type", "object.size=[a,b,c]", {"object.size[0] = a"}),
      S("type", "table.enabled=maybe", {"table.enabled = maybe", "true or false"}),
      S("type", "servo=3", {"servo = 3", "expected a mapping"}),
      S("type", "object.kind=[rope]", {"object.kind = [rope]", "expected a string"}),
      S("type", "grippers=5", {"grippers = 5", "expected a list"}),
      S("type", "lattice.nodes=[2147483648,8,3]", {"lattice.nodes[0] = 2147483648", "integer out of range"}),
      // --- object: stiffness / density / size / resolution -------------------------------
      S("object", "object.kind=jelly", {"object.kind = jelly", "must be one of"}),
      S("object", "object.stiffness.youngs_modulus=-1", {"object.stiffness.youngs_modulus = -1", "must be in [0, "}),
      S("object", "object.stiffness.youngs_modulus=1e13", {"object.stiffness.youngs_modulus = 1e13"}),
      S("object", "object.stiffness.poisson=0.5", {"object.stiffness.poisson = 0.5", "[0, 0.5)"}),
      S("object", "object.stiffness.poisson=-0.2", {"object.stiffness.poisson = -0.2"}),
      S("object", "object.stiffness.stretch=-3", {"object.stiffness.stretch = -3"}),
      S("object", "object.stiffness.bending=1e10", {"object.stiffness.bending = 1e10", "must be <="}),
      S("object", "object.density=-50", {"object.density = -50"}),
      S("object", "object.density=1e6", {"object.density = 1e6"}),
      S("object", "object.mass=-0.1", {"object.mass = -0.1"}),
      S("object", "object.mass_damping=1e4", {"object.mass_damping = 1e4"}),
      S("object", "object.size=[-0.1,0.01,0.01]", {"object.size[0] = -0.1", "must be in [0, 10]"}),
      S("object", "object.size=[0.7,0.01,20]", {"object.size[2] = 20"}),
      S("object", "object.resolution=[1000000000,3,3]", {"object.resolution[0] = 1000000000", "[0, 200]"}),
      S("object", "object.resolution=[50,-1,3]", {"object.resolution[1] = -1"}),
      S("object", "object.surface_samples=3", {"object.surface_samples = 3", "[4, 1000000]"}),
      S("object", "object.surface_samples=1000000000", {"object.surface_samples = 1000000000"}),
      S("object", "object.surface_facing=down", {"object.surface_facing = down", "all, up"}),
      S("object", "object.position=[0,0,1000]", {"object.position[2] = 1000"}),
      S("object", "object.rpy=[0,0,1000]", {"object.rpy[2] = 1000"}),
      // --- lattice ---------------------------------------------------------------------
      S("lattice", "lattice.nodes=[8,1,3]", {"lattice.nodes[1] = 1", "[2, 100]"}),
      S("lattice", "lattice.nodes=[100000,8,3]", {"lattice.nodes[0] = 100000"}),
      S("lattice", "lattice.margin=-0.01", {"lattice.margin = -0.01"}),
      S("lattice", "lattice.margin=5", {"lattice.margin = 5"}),
      S("lattice", "lattice.weights=cubic", {"lattice.weights = cubic", "uniform, cotangent"}),
      // --- grippers --------------------------------------------------------------------
      S("grippers", "grippers[0].radius=0", {"grippers[0].radius = 0", "(0, 1]"}),
      S("grippers", "grippers[1].radius=-0.02", {"grippers[1].radius = -0.02"}),
      S("grippers", "grippers[0].radius=3", {"grippers[0].radius = 3"}),
      S("grippers", "grippers[0].k_nearest=-1", {"grippers[0].k_nearest = -1"}),
      S("grippers", "grippers[0].grasp=[0,0,50]", {"grippers[0].grasp[2] = 50"}),
      S("grippers", "grippers[0].grasp=[-0.9,0,0]", {"grippers[0].grasp[0] = -0.9", "within the object's extent"}),
      S("grippers", "grippers[1].grasp=[0.3,0.2,0]", {"grippers[1].grasp[1] = 0.2", "extent"}),
      {"grippers", "", {"grippers[1].regrasp=[2,0,0]", "initial_path.from=rest"}, {"grippers[1].regrasp[0] = 2", "extent"}},
      S("grippers", "grippers[1].name=a", {"grippers[1].name = a", "unique"}),
      S("grippers", "grippers[0].name=''", {"grippers[0].name", "non-empty"}),
      S("grippers", "grippers=[]", {"grippers = []", "at least one gripper"}),
      // --- paths -----------------------------------------------------------------------
      S("paths", "desired_path.segments[0].duration=0", {"desired_path.segments[0].duration = 0", "(0, 600]"}),
      S("paths", "initial_path.segments[0].duration=-2", {"initial_path.segments[0].duration = -2"}),
      S("paths", "initial_path.segments[0].duration=1e6", {"initial_path.segments[0].duration = 1e6"}),
      S("paths", "desired_path.settle=-1", {"desired_path.settle = -1"}),
      S("paths", "initial_path.settle=1e5", {"initial_path.settle = 1e5"}),
      S("paths", "desired_path.segments[0].grippers[0].translate=[100,0,0]",
        {"desired_path.segments[0].grippers[0].translate[0] = 100"}),
      S("paths", "desired_path.segments[0].grippers[0].rotate=[0,0,1e4]",
        {"desired_path.segments[0].grippers[0].rotate[2] = 10000"}),
      S("paths", "desired_path.from=previous", {"desired_path.from = previous", "starts from rest"}),
      S("paths", "initial_path.from=middle", {"initial_path.from = middle", "rest, previous"}),
      S("paths", "desired_path.segments[0].grippers=[{},{},{}]",
        {"desired_path.segments[0].grippers = 3", "at most one move per gripper"}),
      // --- servo: gains, speeds, damping, region ------------------------------------------
      S("servo", "servo.gain=0", {"servo.gain = 0", "(0, 100]"}),
      S("servo", "servo.gain=1e3", {"servo.gain = 1e3"}),
      S("servo", "servo.axis_gains=[1,1,1,-1,1,1]", {"servo.axis_gains[3] = -1"}),
      S("servo", "servo.probe_jacobians=[exact,sim]", {"servo.probe_jacobians[1] = sim"}),
      S("servo", "servo.axis_gains=[0,0,0,0,0,0]", {"servo.axis_gains", "at least one axis gain"}),
      S("servo", "servo.ramp=-1", {"servo.ramp = -1"}),
      S("servo", "servo.max_linear_speed=0", {"servo.max_linear_speed = 0"}),
      S("servo", "servo.max_linear_speed=50", {"servo.max_linear_speed = 50"}),
      S("servo", "servo.max_angular_speed=-0.5", {"servo.max_angular_speed = -0.5"}),
      S("servo", "servo.damping=-1e-4", {"servo.damping = -1e-4"}),
      S("servo", "servo.damping=1e9", {"servo.damping = 1e9"}),
      S("servo", "servo.action_mask=rotation", {"servo.action_mask = rotation", "full, translation, planar"}),
      S("servo", "servo.jacobian=magic", {"servo.jacobian = magic", "must be one of"}),
      S("servo", "servo.region.kind=half", {"servo.region.kind = half"}),
      S("servo", "servo.region.axis=3", {"servo.region.axis = 3", "0, 1 or 2"}),
      S("servo", "servo.region.of=0", {"servo.region.of = 0"}),
      S("servo", "servo.region.half_axis=5", {"servo.region.half_axis = 5"}),
      S("servo", "servo.region.half_side=0", {"servo.region.half_side = 0", "-1 or 1"}),
      Y("servo", "servo: {region: {kind: sections, of: 5, sections: [2, 6]}}\n",
        {"servo.region.sections[1] = 6", "must be <= of (5)"}),
      Y("servo", "servo: {region: {kind: sections, of: 5, sections: [0]}}\n", {"servo.region.sections[0] = 0"}),
      Y("servo", "servo: {region: {kind: sections, of: 5}}\n", {"servo.region.sections = []"}),
      Y("servo", "servo: {region: {kind: nodes}}\n", {"servo.region.nodes = []"}),
      Y("servo", "servo: {region: {kind: nodes, nodes: [3, 9999]}}\n", {"servo.region.nodes[1] = 9999", "lattice nodes"}),
      Y("servo", "servo: {region: {kind: nodes, nodes: [3, 5, 3]}}\n",
        {"servo.region.nodes[2] = 3", "duplicate of servo.region.nodes[0]"}),
      Y("servo", "servo: {region: {kind: nodes, nodes: [-1]}}\n", {"servo.region.nodes[0] = -1"}),
      // --- camera: pose, intrinsics, noise ------------------------------------------------
      S("camera", "camera.intrinsics.width=4", {"camera.intrinsics.width = 4", "[8, 4096]"}),
      S("camera", "camera.intrinsics.height=100000", {"camera.intrinsics.height = 100000"}),
      S("camera", "camera.intrinsics.fx=0", {"camera.intrinsics.fx = 0"}),
      S("camera", "camera.intrinsics.fy=-212", {"camera.intrinsics.fy = -212"}),
      S("camera", "camera.intrinsics.cx=-5", {"camera.intrinsics.cx = -5", "width = 424"}),
      S("camera", "camera.intrinsics.cy=500", {"camera.intrinsics.cy = 500", "height = 240"}),
      S("camera", "camera.intrinsics.near=0", {"camera.intrinsics.near = 0"}),
      S("camera", "camera.intrinsics.far=1e5", {"camera.intrinsics.far = 1e5"}),
      S("camera", "camera.noise.scale=-1", {"camera.noise.scale = -1"}),
      S("camera", "camera.noise.dropout=2", {"camera.noise.dropout = 2", "[0, 0.9]"}),
      S("camera", "camera.noise.enabled=2", {"camera.noise.enabled = 2"}),
      S("camera", "camera.eye=[0,0,1000]", {"camera.eye[2] = 1000"}),
      // --- table -----------------------------------------------------------------------
      S("table", "table.height=100", {"table.height = 100"}),
      S("table", "table.friction=-0.5", {"table.friction = -0.5"}),
      // --- sim: rates, dt, gravity ----------------------------------------------------------
      S("sim", "sim.mode=static", {"sim.mode = static", "quasi_static, dynamic"}),
      S("sim", "sim.control_rate=0", {"sim.control_rate = 0", "[1, 1000]"}),
      S("sim", "sim.control_rate=1e5", {"sim.control_rate = 1e5"}),
      S("sim", "sim.dt=-0.001", {"sim.dt = -0.001"}),
      S("sim", "sim.dt=0.5", {"sim.dt = 0.5", "[0, 0.1]"}),
      S("sim", "sim.gravity=-9.81", {"sim.gravity = -9.81"}),
      S("sim", "sim.gravity=1e3", {"sim.gravity = 1e3"}),
      // --- stop criteria ---------------------------------------------------------------
      S("stop", "stop.duration=0", {"stop.duration = 0", "(0, 3600]"}),
      S("stop", "stop.duration=1e7", {"stop.duration = 1e7"}),
      S("stop", "stop.max_steps=-1", {"stop.max_steps = -1"}),
      S("stop", "stop.max_steps=2000000000", {"stop.max_steps = 2000000000"}),
      S("stop", "stop.threshold=0", {"stop.threshold = 0"}),
      S("stop", "stop.threshold=5", {"stop.threshold = 5"}),
      S("stop", "stop.stall_window=0", {"stop.stall_window = 0"}),
      S("stop", "stop.stall_time_constants=-1", {"stop.stall_time_constants = -1"}),
      S("stop", "stop.stall_ratio=1.5", {"stop.stall_ratio = 1.5"}),
      S("stop", "stop.diverge_factor=1", {"stop.diverge_factor = 1", "(1, 1e6]"}),
      S("stop", "stop.diverge_factor=1e9", {"stop.diverge_factor = 1e9"}),
      // --- planner ---------------------------------------------------------------------
      S("planner", "planner.mode=greedy", {"planner.mode = greedy", "none, targets, auto"}),
      S("planner", "planner.switch_threshold=0", {"planner.switch_threshold = 0"}),
      {"planner", "", {"planner.mode=targets", "planner.targets=[-1]"}, {"planner.targets[0] = -1"}},
      {"planner", "", {"planner.mode=targets", "planner.targets=[0.5,9]"}, {"planner.targets[1] = 9", "initial path's 2 s"}},
      {"planner", "", {"planner.mode=targets"}, {"planner.targets = []"}},
      // --- identity --------------------------------------------------------------------
      S("identity", "name=''", {"name = ''", "non-empty file name"}),
      S("identity", "name=a/b", {"name = 'a/b'", "no '/'"}),
      // --- contradictory fields ----------------------------------------------------------
      S("contradictory", "camera.target=[0,0,1]", {"camera.target = [0, 0, 1]", "must differ from camera.eye"}),
      S("contradictory", "camera.up=[0,0,1]", {"camera.up = [0, 0, 1]", "not be parallel to the view direction"}),
      S("contradictory", "camera.up=[0,0,0]", {"camera.up = [0, 0, 0]", "non-zero"}),
      {"contradictory", "", {"camera.intrinsics.near=2", "camera.intrinsics.far=1"}, {"camera.intrinsics.near = 2", "< far (1)"}},
      {"contradictory", "", {"sim.control_rate=30", "sim.dt=0.05"}, {"sim.dt = 0.05", "1 / sim.control_rate"}},
      S("contradictory", "grippers[0].regrasp=[-0.3,0,0]", {"initial_path.from = previous", "regrasp"}),
      {"contradictory", "", {"planner.switch_threshold=0.001", "stop.threshold=0.005"},
       {"planner.switch_threshold = 0.001", ">= stop.threshold (0.005)"}},
      S("contradictory", "planner.targets=[1]", {"planner.targets = <1 entries>", "mode is 'none'"}),
      Y("contradictory", "servo: {region: {kind: full, sections: [1]}}\n", {"servo.region.sections", "kind is 'full'"}),
      Y("contradictory", "servo: {region: {kind: quarter, nodes: [1]}}\n", {"servo.region.nodes", "kind is 'quarter'"}),
      // --- override syntax ------------------------------------------------------------------
      S("override", "grippers[7].radius=1", {"grippers[7].radius=1", "out of range"}),
      S("override", "grippers[x].radius=1", {"'x' must be a list index"}),
      S("override", "name.sub=1", {"'sub' is below a scalar"}),
  };
}

}  // namespace

TEST_CASE("the base scenario of the bad-input table is valid (negative control)", "[bench][bad_input]") {
  const Scenario s = ParseScenario(kBase, "bad.yaml");
  CHECK(s.grippers.size() == 2);
  CHECK(s.object.size[0] == 0.7);
}

TEST_CASE("bad scenario input: every row throws, naming file, key path and value", "[bench][bad_input]") {
  const auto rows = Rows();
  std::map<std::string, int> per_family;
  for (const Row& r : rows) {
    std::string label = r.family;
    for (const auto& s : r.set) label += " --set " + s;
    if (!r.yaml.empty()) label += " yaml: " + r.yaml;
    INFO(label);
    const std::string m = Message(r);
    INFO("message: " << m);
    CHECK(m != "<no exception>");
    CHECK_THAT(m, Catch::StartsWith("bad.yaml"));
    for (const auto& w : r.want) CHECK_THAT(m, Catch::Contains(w));
    ++per_family[r.family];
  }
  std::string counts;
  for (const auto& [f, n] : per_family) counts += fmt::format(" {}={}", f, n);
  std::cout << "bad-input table: " << rows.size() << " scenario inputs tried:" << counts << "\n";
  CHECK(rows.size() >= 150);
}

namespace {
struct TempDir {
  fs::path p = fs::temp_directory_path() / ("softbench-bad-input-" + std::to_string(getpid()));
  TempDir() { fs::create_directories(p / "suites"); }
  ~TempDir() { fs::remove_all(p); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(p / "suites" / name) << text;
    return (p / "suites" / name).string();
  }
};
std::string SuiteMessage(const std::string& file) {
  try {
    LoadSuite(file);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}
}  // namespace

TEST_CASE("bad suite input and missing files name the file and the key", "[bench][bad_input]") {
  TempDir d;
  const std::string ok = "name: s\nepisodes:\n  - {scenario: T2.1}\n";
  REQUIRE(SuiteMessage(d.Write("ok.yaml", ok)) == "<no exception>");  // negative control
  const std::vector<std::pair<std::string, std::vector<std::string>>> rows = {
      {"name: s\nepisodes: [\n", {"malformed YAML"}},
      {"name: s\nepisodez: []\n", {"unknown key 'episodez'", "did you mean 'episodes'"}},
      {"name: s\nepisodes:\n  - {scenario: T2.1, sed: [1]}\n", {"episodes[0].sed", "did you mean"}},
      {"name: s\ntimeout: -5\nepisodes:\n  - {scenario: T2.1}\n", {"timeout = -5", "must be > 0"}},
      {"name: s\ntimeout: soon\nepisodes:\n  - {scenario: T2.1}\n", {"timeout = soon", "finite number"}},
      {"name: s\nseeds: [-1]\nepisodes:\n  - {scenario: T2.1}\n", {"seeds[0] = -1"}},
      {"name: s\nseeds: []\nepisodes:\n  - {scenario: T2.1}\n", {"seeds = []"}},
      {"name: s\nepisodes: []\n", {"episodes = []"}},
      {"name: s\nepisodes:\n  - {name: x}\n", {"episodes[0].scenario"}},
      {"name: s\nepisodes:\n  - {scenario: NO_SUCH_TASK}\n", {"NO_SUCH_TASK"}},
      {"name: s\nepisodes:\n  - {scenario: missing/dir/x.yaml}\n", {"missing/dir/x.yaml"}},
      {"name: s\ngates: {status: [done]}\nepisodes:\n  - {scenario: T2.1}\n", {"gates.status[0] = done"}},
      {"name: s\ngates: {min_reduction: 2}\nepisodes:\n  - {scenario: T2.1}\n", {"gates.min_reduction = 2"}},
      {"name: s\nset: [\"servo.gain\"]\nepisodes:\n  - {scenario: T2.1}\n", {"servo.gain", "key.path=value"}},
      // Two episodes of one name would write the same folders (negative control below).
      {"name: s\nepisodes:\n  - {scenario: T2.1}\n  - {scenario: T2.1, set: [\"servo.gain=0.5\"]}\n",
       {"episodes[1].name = T2.1", "also the name of episodes[0]"}},
      {"name: s\nepisodes:\n  - {scenario: T2.1, name: a}\n  - {scenario: T2.2, name: a}\n", {"episodes[1].name = a"}},
  };
  REQUIRE(SuiteMessage(d.Write("named.yaml", "name: s\nepisodes:\n  - {scenario: T2.1}\n  - {scenario: T2.1, name: b}\n")) ==
          "<no exception>");
  int n = 1;
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string file = d.Write(fmt::format("bad{}.yaml", i), rows[i].first);
    INFO(rows[i].first);
    const std::string m = SuiteMessage(file);
    INFO(m);
    CHECK_THAT(m, Catch::Contains(fmt::format("bad{}.yaml", i)) || Catch::Contains("NO_SUCH_TASK") ||
                      Catch::Contains("missing/dir"));
    for (const auto& w : rows[i].second) CHECK_THAT(m, Catch::Contains(w));
    ++n;
  }
  // Missing files: scenario and suite.
  CHECK_THAT(SuiteMessage((d.p / "suites/nope.yaml").string()), Catch::Contains("nope.yaml: cannot open"));
  std::string sm;
  try {
    LoadScenario((d.p / "nope.yaml").string());
  } catch (const std::invalid_argument& e) {
    sm = e.what();
  }
  CHECK_THAT(sm, Catch::Contains("nope.yaml: cannot open"));
  n += 2;
  std::cout << "bad-input table: " << n << " suite / missing-file inputs tried\n";
}
