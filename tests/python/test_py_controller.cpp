// PyController: the Python side of the controller interface, through an embedded interpreter
// (no bench needed): the dicts it passes, the replies it accepts, and the containment of a
// Python controller that raises, returns NaN or the wrong number of twists, or overruns.
#include <catch2/catch.hpp>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "py_controller.h"

namespace py = pybind11;
using sb::python::LoadPythonController;
using sb::python::PyController;
using sb::python::PythonControllerError;

namespace {

std::string Script(const std::string& name) { return std::string(SOFTBENCH_TESTS_PYTHON_DIR) + "/" + name; }

sb::ctrl::EpisodeInfo TwoGrippers() {
  sb::ctrl::EpisodeInfo info;
  info.object_kind = "paper";
  info.rest_cloud.resize(3, 4);
  for (int i = 0; i < 4; ++i) info.rest_cloud.col(i) = sb::Vec3(i, 10 + i, 20 + i);
  info.region = {1, 3};
  info.camera.X_WC.translation() = sb::Vec3(0, 0, 1);
  info.num_grippers = 2;
  info.gripper_names = {"left", "right"};
  info.allowed = {true, true, true, false, false, false};
  info.seed = 7;
  return info;
}

// Runs `f` and returns the message of the PythonControllerError it must throw.
template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const PythonControllerError& e) {
    return e.what();
  }
  FAIL("no PythonControllerError");
  return "";
}

struct Fixture {
  Fixture() { sb::python::EnsureInterpreter(); }
};

}  // namespace

TEST_CASE_METHOD(Fixture, "PyController passes info, grasp and observations as NumPy dicts", "[python]") {
  auto c = LoadPythonController(Script("contract.py"), "Recorder",
                                {{"gain", "0.5"}, {"n", "3"}, {"name", "abc"}, {"timeout_s", "2"}});
  const sb::ctrl::EpisodeInfo info = TwoGrippers();
  c->Begin(info);
  sb::ctrl::Grasp grasp;
  grasp.X_WG = {sb::Isometry3::Identity(), sb::Isometry3::Identity()};
  grasp.X_WG[1].translation() = sb::Vec3(0.1, 0.2, 0.3);
  grasp.held = {{0, 1}, {3}};
  c->OnGrasp(grasp);

  sb::PointCloud cloud;
  cloud.p_W.resize(3, 2);
  cloud.p_W << 1, 2, 3, 4, 5, 6;  // points (1,3,5), (2,4,6)
  std::vector<float> depth(3 * 2, 0.5f);
  sb::ctrl::Observation frame;
  frame.time = 1.5, frame.phase_time = 0.5, frame.phase = "desired";
  frame.cloud = &cloud;
  frame.depth = {3, 2, depth.data()};
  frame.X_WG = grasp.X_WG;
  const sb::ctrl::Report rep = c->Observe(frame);
  CHECK(rep.status == "ok");
  CHECK(std::isnan(rep.estimate));
  depth[0] = 9.f;  // the controller got a copy
  c->OnDesiredShape();
  c->OnServoStart();
  const sb::ctrl::Action a = c->Act(0.0);

  REQUIRE(a.twists.size() == 2);
  CHECK(a.twists[1].v.isApprox(sb::Vec3(0.06, 0.07, 0.08)));
  CHECK(a.twists[1].w.isApprox(sb::Vec3(0.09, 0.10, 0.11)));
  CHECK_FALSE(a.done);

  py::gil_scoped_acquire gil;
  const py::object r = c->Object();
  py::dict o = r.attr("options");
  CHECK(py::isinstance<py::float_>(o["gain"]));
  CHECK(o["gain"].cast<double>() == 0.5);
  CHECK(py::isinstance<py::int_>(o["n"]));
  CHECK(o["name"].cast<std::string>() == "abc");
  CHECK(py::str(r.attr("calls")).cast<std::string>() ==
        "['begin', 'on_grasp', 'observe', 'on_desired_shape', 'on_servo_start', 'act']");

  py::dict i = r.attr("info");
  auto rest = i["rest_cloud"].cast<py::array_t<double>>();
  REQUIRE(rest.ndim() == 2);
  CHECK(rest.shape(0) == 4);
  CHECK(rest.shape(1) == 3);
  CHECK(rest.at(2, 1) == 12.0);  // point 2 = (2, 12, 22)
  CHECK(i["region"].attr("tolist")().cast<std::vector<int>>() == std::vector<int>{1, 3});
  CHECK(i["allowed"].attr("tolist")().cast<std::vector<bool>>() ==
        std::vector<bool>{true, true, true, false, false, false});
  CHECK(i["camera"]["K"]["fx"].cast<double>() == info.camera.K.fx);
  CHECK(i["camera"]["X_WC"].cast<py::array_t<double>>().at(2, 3) == 1.0);
  CHECK(i["num_grippers"].cast<int>() == 2);
  CHECK(i["gripper_names"].cast<std::vector<std::string>>() == info.gripper_names);
  CHECK(i["seed"].cast<unsigned>() == 7);
  CHECK(i["object_kind"].cast<std::string>() == "paper");

  py::dict g = r.attr("grasp");
  CHECK(g["X_WG"].cast<py::list>()[1].cast<py::array_t<double>>().at(1, 3) == 0.2);
  CHECK(g["held"].cast<py::list>()[0].attr("tolist")().cast<std::vector<int>>() == std::vector<int>{0, 1});
  CHECK_FALSE(g["regrasp"].cast<bool>());

  py::dict ob = r.attr("obs");
  auto pts = ob["cloud"].cast<py::array_t<double>>();
  CHECK(pts.shape(0) == 2);
  CHECK(pts.at(1, 0) == 2.0);
  CHECK(pts.at(1, 2) == 6.0);
  auto z = ob["depth"].cast<py::array_t<float>>();
  CHECK(z.shape(0) == 2);
  CHECK(z.shape(1) == 3);
  CHECK(z.at(0, 0) == 0.5f);
  CHECK(py::str(ob["depth"].attr("dtype")).cast<std::string>() == "float32");
  CHECK(ob["X_WG"].cast<py::array_t<double>>().ndim() == 3);
  CHECK(ob["X_WG"].cast<py::array_t<double>>().at(1, 2, 3) == 0.3);
  CHECK(ob["phase"].cast<std::string>() == "desired");
  CHECK(ob["time"].cast<double>() == 1.5);
}

TEST_CASE_METHOD(Fixture, "PyController accepts the documented replies of observe and act", "[python]") {
  auto c = LoadPythonController(Script("contract.py"), "Recorder", {});
  c->Begin(TwoGrippers());
  sb::ctrl::Observation frame;
  frame.phase = "servo";
  frame.X_WG.assign(2, sb::Isometry3::Identity());
  auto set = [&](const char* attr, const char* python) {
    py::gil_scoped_acquire gil;
    py::dict scope;
    scope["np"] = py::module_::import("numpy");
    c->Object().attr(attr) = py::eval(python, scope);
  };

  set("reply_observe", "0.012");
  CHECK(c->Observe(frame).estimate == 0.012);
  set("reply_observe", "float('nan')");
  CHECK(std::isnan(c->Observe(frame).estimate));
  set("reply_observe", "{'estimate': 0.5, 'lost': True, 'status': 'searching', 'reason': 'no points', "
                       "'diagnostics': {'inliers': 12, 'mode': 'coarse', 'skipped': float('nan')}}");
  const sb::ctrl::Report rep = c->Observe(frame);
  CHECK(rep.estimate == 0.5);
  CHECK(rep.lost);
  CHECK(rep.status == "searching");
  CHECK(rep.reason == "no points");
  REQUIRE(rep.diagnostics.values.size() == 1);  // NaN = not reported
  CHECK(rep.diagnostics.values[0].first == "inliers");
  CHECK(rep.diagnostics.values[0].second == 12.0);
  REQUIRE(rep.diagnostics.labels.size() == 1);
  CHECK(rep.diagnostics.labels[0].second == "coarse");

  set("reply_act", "{'twists': [[1, 2, 3, 4, 5, 6], [0, 0, 0, 0, 0, 0]], 'diagnostics': {'gain': 0.3}}");
  sb::ctrl::Action a = c->Act(0.1);
  CHECK(a.twists[0].w.z() == 6.0);
  CHECK(a.diagnostics.values.at(0).second == 0.3);
  set("reply_act", "{'done': True, 'reason': 'below my threshold'}");
  a = c->Act(0.2);
  CHECK(a.done);
  CHECK(a.reason == "below my threshold");
  REQUIRE(a.twists.size() == 2);
  CHECK(a.twists[1].AsVector().isZero());

  // Replies outside the contract name the method and the problem.
  set("reply_observe", "{'estimat': 0.1}");
  CHECK_THAT(ErrorOf([&] { c->Observe(frame); }), Catch::Contains("observe: returned the unknown key 'estimat'"));
  set("reply_observe", "float('inf')");
  CHECK_THAT(ErrorOf([&] { c->Observe(frame); }), Catch::Contains("estimate is not finite"));
  set("reply_observe", "{'status': 'two words'}");
  CHECK_THAT(ErrorOf([&] { c->Observe(frame); }), Catch::Contains("is not one word"));
  set("reply_observe", "{'diagnostics': {'Bad Name': 1.0}}");
  CHECK_THAT(ErrorOf([&] { c->Observe(frame); }), Catch::Contains("diagnostics name 'Bad Name'"));
  set("reply_act", "np.zeros((2, 5))");
  CHECK_THAT(ErrorOf([&] { c->Act(0.3); }), Catch::Contains("act: twists has shape 2×5, expected 2×6"));
  set("reply_act", "'fast'");
  CHECK_THAT(ErrorOf([&] { c->Act(0.3); }), Catch::Contains("act: twists"));
  set("reply_act", "{'twists': np.zeros((2, 6)), 'speed': 1}");
  CHECK_THAT(ErrorOf([&] { c->Act(0.3); }), Catch::Contains("unknown key 'speed'"));
  set("reply_act", "[[0, 0, 0, 0, 0, float('inf')], [0, 0, 0, 0, 0, 0]]");
  CHECK_THAT(ErrorOf([&] { c->Act(0.3); }), Catch::Contains("gripper 0 component 5 is not finite"));
}

TEST_CASE_METHOD(Fixture, "A Python controller that misbehaves throws a message naming it and the problem", "[python]") {
  const sb::ctrl::EpisodeInfo info = TwoGrippers();
  {
    auto c = LoadPythonController(Script("bad_controllers.py"), "Raises", {});
    c->Begin(info);
    try {
      c->Act(0);
      FAIL("no exception");
    } catch (const PythonControllerError& e) {
      const std::string what = e.what();
      CHECK_THAT(what, Catch::StartsWith("python controller Raises (" + Script("bad_controllers.py") +
                                         "): act: raised ZeroDivisionError"));
      CHECK_THAT(e.traceback(), Catch::Contains("Traceback (most recent call last)"));
      CHECK_THAT(e.traceback(), Catch::Contains("in _divide"));
      CHECK_THAT(what, Catch::Contains("in _divide"));  // the tail of what()
      CHECK(c->LastTraceback() == e.traceback());
    }
  }
  {
    auto c = LoadPythonController(Script("bad_controllers.py"), "NanTwist", {});
    c->Begin(info);
    CHECK_THAT(ErrorOf([&] { c->Act(0); }), Catch::Contains("NanTwist (" + Script("bad_controllers.py") +
                                                            "): act: twists: gripper 0 component 0 is not finite"));
  }
  {
    auto c = LoadPythonController(Script("bad_controllers.py"), "WrongCount", {});
    c->Begin(info);
    CHECK_THAT(ErrorOf([&] { c->Act(0); }), Catch::Contains("act: twists holds 3 twists for 2 grippers"));
  }
  {  // blocked in C (time.sleep): reported when the call returns
    auto c = LoadPythonController(Script("bad_controllers.py"), "Sleeps", {{"timeout_s", "0.2"}, {"sleep_s", "0.5"}});
    c->Begin(info);
    CHECK_THAT(ErrorOf([&] { c->Act(0); }), Catch::Contains("Sleeps (" + Script("bad_controllers.py") +
                                                            "): act: exceeded timeout_s = 0.2 s"));
    py::gil_scoped_acquire gil;
    CHECK_NOTHROW(py::exec("x = sum(range(100000))"));  // no stale asynchronous exception
  }
  {  // a pure-Python loop: interrupted at the limit
    auto c = LoadPythonController(Script("contract.py"), "Busy", {{"timeout_s", "0.3"}});
    c->Begin(info);
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_THAT(ErrorOf([&] { c->Act(0); }), Catch::Contains("Busy (" + Script("contract.py") +
                                                            "): act: exceeded timeout_s = 0.3 s (interrupted after"));
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 3.0);
  }
}

TEST_CASE_METHOD(Fixture, "Loading a Python controller: errors name the script and the class", "[python]") {
  using Catch::Contains;
  auto load_error = [](const std::string& script, const std::string& cls,
                       const std::map<std::string, std::string>& options = {}) {
    try {
      LoadPythonController(script, cls, options);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no std::invalid_argument");
  };
  CHECK_THAT(load_error("/nonexistent/c.py", "Controller"),
             Contains("python controller Controller (/nonexistent/c.py): cannot load it: FileNotFoundError"));
  CHECK_THAT(load_error(Script("contract.py"), "Nope"), Contains("defines no 'Nope' (it defines ActOnly, BadInit"));
  CHECK_THAT(load_error(Script("contract.py"), "NoAct"), Contains("has no act(t) method"));
  CHECK_THAT(load_error(Script("contract.py"), "BadInit"),
             Contains("__init__(options) raised ValueError: gain must be positive"));
  CHECK_THAT(load_error(Script("contract.py"), "ActOnly", {{"timeout_s", "soon"}}),
             Contains("controller.options.timeout_s = soon: must be a number > 0"));

  // __init__(info, options): built at begin.
  auto c = LoadPythonController(Script("contract.py"), "WithInfo", {{"gain", "0.25"}});
  c->Begin(TwoGrippers());
  const sb::ctrl::Action a = c->Act(0);
  REQUIRE(a.twists.size() == 2);
  CHECK(a.twists[1].w.z() == 0.25);
}

TEST_CASE_METHOD(Fixture, "PyController takes the GIL itself when called from another thread", "[python]") {
  std::unique_ptr<PyController> c = LoadPythonController(Script("contract.py"), "ActOnly", {});
  std::vector<sb::Twist> twists;
  std::string error;
  std::thread t([&] {
    try {
      c->Begin(TwoGrippers());
      sb::ctrl::Observation frame;
      c->Observe(frame);
      twists = c->Act(0).twists;
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  t.join();
  CHECK(error.empty());
  CHECK(twists.size() == 2);
}
