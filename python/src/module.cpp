// The `softbench._softbench` extension: the bench's episodes for Python (see softbench/__init__.py
// for the documented API). Long C++ calls (run_episode, Env.reset/step/close) run without the
// GIL; a Python controller takes it back in each callback (PyController).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>

#include "convert.h"
#include "py_controller.h"
#include "softbench/bench/catalogue.h"
#include "softbench/bench/controllers.h"
#include "softbench/bench/episode.h"
#include "softbench/bench/scenario.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace sb::python {
namespace {

std::vector<bench::Override> Overrides(const std::vector<std::string>& set, std::optional<long long> seed) {
  std::vector<bench::Override> ov;
  for (const auto& s : set) ov.push_back(bench::ParseOverride(s));
  if (seed) ov.push_back({"seed", std::to_string(*seed)});
  return ov;
}

bench::Scenario Load(const std::string& scenario, const std::vector<std::string>& set, std::optional<long long> seed) {
  return bench::LoadScenario(bench::ResolveScenarioPath(scenario), Overrides(set, seed));
}

// A YAML single-quoted scalar (any text, e.g. a path with ': ' or '#').
std::string YamlQuoted(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

py::object JsonToPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::dict EnvObservationToDict(const bench::EnvObservation& o) {
  return ObservationToDict(o.time, o.phase_time, o.phase, &o.cloud, o.depth_width, o.depth_height,
                           o.depth.empty() ? nullptr : o.depth.data(), o.X_WG);
}

py::dict RunEpisode(const std::string& scenario, const py::object& controller, std::optional<std::string> out,
                    std::optional<long long> seed, std::vector<std::string> set, bool plots, bool figures,
                    double timeout, bool verbose) {
  bench::EpisodeOptions eo;
  eo.plots = plots, eo.figures = figures, eo.max_wall_seconds = timeout, eo.verbose = verbose;
  if (py::isinstance<py::str>(controller)) {
    set.push_back("controller.name=" + controller.cast<std::string>());
  } else {
    // Recorded in scenario.resolved.yaml so that the folder says what ran (and reruns from the
    // CLI when the class accepts cls(options)); a class without a source file (defined
    // interactively) is named by its module, e.g. "<__main__>".
    const py::handle cls = PyType_Check(controller.ptr()) ? py::handle(controller) : py::type::handle_of(controller);
    std::string file = PythonSourceFile(controller);
    if (file.empty()) file = "<" + std::string(py::str(cls.attr("__module__"))) + ">";
    set.push_back("controller.name=python");
    set.push_back("controller.script=" + YamlQuoted(file));
    set.push_back("controller.class=" + YamlQuoted(py::str(cls.attr("__qualname__"))));
  }
  const bench::Scenario s = Load(scenario, set, seed);
  const std::string dir = out ? *out : "results/" + s.name;
  nlohmann::json summary;
  if (py::isinstance<py::str>(controller)) {
    py::gil_scoped_release release;
    summary = bench::RunEpisode(s, dir, eo);
  } else {
    const std::string who = DescribePythonObject(controller);
    std::unique_ptr<ctrl::Controller> c;
    if (PyType_Check(controller.ptr()))  // a class: instantiated like the CLI's controller.script
      c = InstantiatePythonClass(controller, who, s.controller.options);
    else
      c = std::make_unique<PyController>(controller, who, TimeoutOption(s.controller.options, who));
    py::gil_scoped_release release;
    summary = bench::RunEpisode(s, dir, eo, std::move(c));
  }
  return JsonToPython(summary);
}

/// The step-wise episode: the Python caller is the controller.
class PyEnv {
 public:
  PyEnv(const std::string& scenario, std::optional<long long> seed, const std::vector<std::string>& set,
        std::optional<std::string> out)
      : scenario_(Load(scenario, set, seed)) {
    py::gil_scoped_release release;
    env_ = std::make_unique<bench::Env>(scenario_, out ? *out : "");
  }
  ~PyEnv() {
    py::gil_scoped_release release;
    env_.reset();
  }

  py::dict Reset() {
    bench::EnvStep r;
    {
      py::gil_scoped_release release;
      r = Get().Reset();
    }
    num_grippers_ = static_cast<int>(r.obs.X_WG.size());
    return EnvObservationToDict(r.obs);
  }

  py::tuple Step(const py::object& twists) {
    if (num_grippers_ == 0) throw std::runtime_error("softbench.Env.step: call reset() first");
    const std::vector<Twist> tw = TwistsFromPython(twists, num_grippers_, "Env.step: twists");
    bench::EnvStep r;
    {
      py::gil_scoped_release release;
      r = Get().Step(tw);
    }
    return py::make_tuple(EnvObservationToDict(r.obs), r.shape_rmse_m, r.done, py::dict("status"_a = r.status));
  }

  py::dict Info() { return InfoToDict(Get().Info()); }

  py::object Close() {
    if (!env_) return summary_;
    if (num_grippers_ == 0) {  // never reset: no episode to end
      py::gil_scoped_release release;
      env_.reset();
      return summary_;
    }
    nlohmann::json summary;
    {
      py::gil_scoped_release release;
      summary = env_->Close();
      env_.reset();
    }
    summary_ = JsonToPython(summary);
    return summary_;
  }

  std::string ScenarioYaml() const { return bench::ToYaml(scenario_); }

 private:
  bench::Env& Get() {
    if (!env_) throw std::runtime_error("softbench.Env: closed");
    return *env_;
  }
  bench::Scenario scenario_;
  std::unique_ptr<bench::Env> env_;
  int num_grippers_ = 0;
  py::object summary_ = py::none();
};

}  // namespace
}  // namespace sb::python

PYBIND11_MODULE(_softbench, m) {
  using namespace sb;
  m.doc() = "softbench episodes for Python controllers (C++ core; see the softbench package docstring)";

  m.def("load_scenario",
        [](const std::string& name, const std::vector<std::string>& set) {
          return bench::ToYaml(python::Load(name, set, std::nullopt));
        },
        "name_or_file"_a, "set"_a = std::vector<std::string>{},
        "The resolved scenario (every default filled in) as YAML text.");
  m.def("controllers",
        [] {
          std::vector<std::pair<std::string, std::string>> out;
          for (const auto& c : bench::Controllers()) out.emplace_back(c.name, c.description);
          return out;
        },
        "The registered controllers as (name, description).");
  m.def("run_episode", &python::RunEpisode, "scenario"_a, "controller"_a, "out"_a = py::none(), "seed"_a = py::none(),
        "set"_a = std::vector<std::string>{}, "plots"_a = true, "figures"_a = true, "timeout"_a = 0.0,
        "verbose"_a = false, "One episode; writes the results folder and returns summary.json as a dict.");
  m.def("episodes_available", &bench::EpisodesAvailable);

  py::class_<python::PyEnv>(m, "Env")
      .def(py::init<const std::string&, std::optional<long long>, const std::vector<std::string>&,
                    std::optional<std::string>>(),
           "scenario"_a, "seed"_a = py::none(), "set"_a = std::vector<std::string>{}, "out"_a = py::none())
      .def("reset", &python::PyEnv::Reset)
      .def("step", &python::PyEnv::Step, "twists"_a)
      .def_property_readonly("info", &python::PyEnv::Info)
      .def_property_readonly("scenario_yaml", &python::PyEnv::ScenarioYaml)
      .def("close", &python::PyEnv::Close);
}
