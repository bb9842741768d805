// Per-frame overhead of a Python controller: the same trivial logic (observe nothing, act zero
// twists) behind the controller interface in C++ and in Python (PyController), timed per call
// on a synthetic frame of typical size. Medians and 90th percentiles over N calls [µs].
//
//   softbench_python_overhead [--calls N] [--points M] [--grippers G]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "py_controller.h"

namespace {

using Clock = std::chrono::steady_clock;

class TrivialCpp final : public sb::ctrl::Controller {
 public:
  void Begin(const sb::ctrl::EpisodeInfo& info) override { g_ = info.num_grippers; }
  void OnGrasp(const sb::ctrl::Grasp&) override {}
  sb::ctrl::Report Observe(const sb::ctrl::Observation&) override { return {}; }
  void OnDesiredShape() override {}
  void OnServoStart() override {}
  sb::ctrl::Action Act(double) override {
    sb::ctrl::Action a;
    a.twists.assign(static_cast<size_t>(g_), sb::Twist{});
    return a;
  }

 private:
  int g_ = 0;
};

struct Stats {
  double median, p90;
};

Stats Time(int calls, const std::function<void()>& f) {
  for (int i = 0; i < std::min(calls / 10, 100); ++i) f();  // warm-up
  std::vector<double> us(static_cast<size_t>(calls));
  for (auto& t : us) {
    const auto t0 = Clock::now();
    f();
    t = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() * 9 / 10]};
}

}  // namespace

int main(int argc, char** argv) {
  int calls = 2000, points = 5000, grippers = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (a == "--calls") calls = v;
    else if (a == "--points") points = v;
    else if (a == "--grippers") grippers = v;
    else {
      std::fprintf(stderr, "usage: %s [--calls N] [--points M] [--grippers G]\n", argv[0]);
      return 2;
    }
  }
  sb::python::EnsureInterpreter();
  {
    pybind11::gil_scoped_acquire gil;
    const auto sys = pybind11::module_::import("sys");
    const auto np = pybind11::module_::import("numpy");
    std::printf("embedded Python %s (%s), numpy %s (%s)\n", std::string(pybind11::str(sys.attr("version"))).substr(0, 6).c_str(),
                std::string(pybind11::str(sys.attr("executable"))).c_str(), std::string(pybind11::str(np.attr("__version__"))).c_str(),
                std::string(pybind11::str(np.attr("__file__"))).c_str());
  }

  sb::ctrl::EpisodeInfo info;
  info.num_grippers = grippers;
  info.gripper_names.assign(static_cast<size_t>(grippers), "g");
  info.rest_cloud = sb::Points::Random(3, 1000);
  sb::PointCloud cloud;
  cloud.p_W = sb::Points::Random(3, points);
  std::vector<float> depth(static_cast<size_t>(info.camera.K.width) * info.camera.K.height, 0.9f);
  sb::ctrl::Observation frame;
  frame.phase = "servo";
  frame.cloud = &cloud;
  frame.depth = {info.camera.K.width, info.camera.K.height, depth.data()};
  frame.X_WG.assign(static_cast<size_t>(grippers), sb::Isometry3::Identity());

  const std::map<std::string, std::string> no_options;
  std::vector<std::pair<std::string, std::unique_ptr<sb::ctrl::Controller>>> controllers;
  controllers.emplace_back("C++ trivial", std::make_unique<TrivialCpp>());
  controllers.emplace_back("Python Trivial",
                           sb::python::LoadPythonController(SOFTBENCH_PYTHON_OVERHEAD_SCRIPT, "Trivial", no_options));
  controllers.emplace_back("Python ActOnly",
                           sb::python::LoadPythonController(SOFTBENCH_PYTHON_OVERHEAD_SCRIPT, "ActOnly", no_options));

  std::printf("per-call wall time [us], %d calls, cloud %d points, depth %dx%d, %d grippers (GIL released between calls)\n",
              calls, points, info.camera.K.width, info.camera.K.height, grippers);
  std::printf("%-16s %18s %18s %18s %18s\n", "controller", "observe", "act", "observe+act", "observe, no depth");
  sb::ctrl::Observation no_depth = frame;  // what the depth image copy costs
  no_depth.depth = {};
  for (auto& [name, c] : controllers) {
    c->Begin(info);
    double t = 0;
    const Stats o = Time(calls, [&] { c->Observe(frame); });
    const Stats a = Time(calls, [&] { c->Act(t += 1.0 / 30); });
    const Stats oa = Time(calls, [&] {
      c->Observe(frame);
      c->Act(t += 1.0 / 30);
    });
    const Stats od = Time(calls, [&] { c->Observe(no_depth); });
    std::printf("%-16s %7.2f (p90 %5.1f) %7.2f (p90 %5.1f) %7.2f (p90 %5.1f) %7.2f (p90 %5.1f)\n", name.c_str(),
                o.median, o.p90, a.median, a.p90, oa.median, oa.p90, od.median, od.p90);
  }
  return 0;
}
