#include "py_controller.h"

#include <pybind11/embed.h>

#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include "convert.h"

namespace sb::python {
namespace {

using Clock = std::chrono::steady_clock;

// Loader and formatting functions, run once per interpreter (kept for the process lifetime).
constexpr const char* kHelpers = R"PY(
import importlib.util, inspect, os, re, sys, traceback

class ControllerTimeout(BaseException):
    """Raised inside a Python controller call that ran past its timeout_s."""

def load_class(script, class_name):
    path = os.path.abspath(script)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such file: {script}")
    name = "softbench_user_" + re.sub(r"\W", "_", os.path.splitext(os.path.basename(path))[0])
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"{script} cannot be loaded as a Python module")
    module = importlib.util.module_from_spec(spec)
    folder = os.path.dirname(path)
    if folder not in sys.path:
        sys.path.insert(0, folder)  # the script may import its neighbours
    sys.modules[name] = module
    spec.loader.exec_module(module)
    cls = getattr(module, class_name, None)
    if cls is None:
        classes = sorted(n for n, v in vars(module).items() if inspect.isclass(v) and v.__module__ == name)
        hint = f" (it defines {', '.join(classes)}; set controller.class)" if classes else ""
        raise AttributeError(f"{script} defines no '{class_name}'{hint}")
    return cls

def wants_info(cls):
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return False
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return sum(1 for p in sig.parameters.values() if p.kind in kinds) >= 2

def source_file(obj):
    try:
        path = inspect.getsourcefile(obj if inspect.isclass(obj) else type(obj))
    except TypeError:
        path = None
    if not path:
        return ""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return path if rel.startswith("..") else rel

def format_exception(etype, value, tb):
    return "".join(traceback.format_exception(etype, value, tb))
)PY";

py::dict& LoaderFunctions() {  // GIL held; the GIL serialises the first call
  static py::dict* functions = nullptr;
  if (!functions) {
    auto* d = new py::dict();  // never destroyed: it would outlive an interpreter shutdown
    (*d)["__builtins__"] = py::module_::import("builtins");
    py::exec(kHelpers, *d);
    functions = d;
  }
  return *functions;
}

// "TypeError: message" and the formatted traceback of a caught Python exception.
std::pair<std::string, std::string> Describe(py::error_already_set& e) {
  std::string problem, tb;
  try {
    problem = py::str(e.type().attr("__name__"));
    const std::string msg = py::str(e.value());
    if (!msg.empty()) problem += ": " + msg;
    tb = py::str(LoaderFunctions()["format_exception"](e.type(), e.value(), e.trace()));
  } catch (const py::error_already_set&) {
    problem = e.what();
  }
  return {problem, tb};
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

bool IsWord(const std::string& s, bool lower_only) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
                    (!lower_only && ((c >= 'A' && c <= 'Z') || c == '-' || c == '.'));
    if (!ok) return false;
  }
  return true;
}

// Python truth value (bool(v)); an error raised by __bool__ propagates.
bool Truthy(const py::handle& v) {
  const int r = PyObject_IsTrue(v.ptr());
  if (r < 0) throw py::error_already_set();
  return r != 0;
}

}  // namespace

PythonControllerError::PythonControllerError(const std::string& message, std::string traceback)
    : std::runtime_error(traceback.empty() ? message : message + "\n" + traceback), traceback_(std::move(traceback)) {}

/// Interrupts a Python call that runs past its deadline: at the deadline it takes the GIL (a
/// running Python thread drops it every switch interval) and raises ControllerTimeout in the
/// calling thread (PyThreadState_SetAsyncExc), which Python delivers at its next bytecode.
/// Arm/Disarm are called with the GIL held; the watchdog sets the exception only while holding
/// the GIL and only for the call still armed, so it can never hit a later call.
class Watchdog {
 public:
  explicit Watchdog(py::object exc_type) : exc_type_(std::move(exc_type)), thread_([this] { Loop(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    // The loop may be waiting for the GIL: let it have it while we wait.
    if (Py_IsInitialized() && PyGILState_Check()) {
      PyThreadState* s = PyEval_SaveThread();
      thread_.join();
      PyEval_RestoreThread(s);
    } else {
      thread_.join();
    }
    if (Py_IsInitialized()) {
      py::gil_scoped_acquire gil;
      exc_type_ = py::object();
    } else {
      exc_type_.release();
    }
  }

  void Arm(double seconds) {
    std::lock_guard<std::mutex> lk(m_);
    ++call_;
    armed_ = true;
    fired_ = false;
    thread_id_ = PyThread_get_thread_ident();
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    // A loop waiting for an older deadline wakes then and re-waits: no wake-up per call.
    if (idle_) cv_.notify_all();
  }
  /// True when the watchdog fired for this call; clears an exception not yet delivered.
  bool Disarm() {
    bool fired;
    {
      std::lock_guard<std::mutex> lk(m_);
      armed_ = false;
      fired = fired_;
    }
    if (fired) PyThreadState_SetAsyncExc(thread_id_, nullptr);
    return fired;
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lk(m_);
    while (!stop_) {
      if (!armed_ || fired_) {
        idle_ = true;
        cv_.wait(lk);
        idle_ = false;
        continue;
      }
      if (Clock::now() < deadline_) {
        cv_.wait_until(lk, deadline_);
        continue;
      }
      const unsigned long long call = call_;
      lk.unlock();
      const PyGILState_STATE g = PyGILState_Ensure();
      lk.lock();
      if (armed_ && call_ == call && !stop_) {
        PyThreadState_SetAsyncExc(thread_id_, exc_type_.ptr());
        fired_ = true;
      }
      lk.unlock();
      PyGILState_Release(g);
      lk.lock();
    }
  }

  py::object exc_type_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false, armed_ = false, fired_ = false, idle_ = false;
  unsigned long long call_ = 0;
  unsigned long thread_id_ = 0;
  Clock::time_point deadline_;
  std::thread thread_;  // last: started after the other members exist
};

PyController::PyController(std::string name, double timeout_s) : name_(std::move(name)), timeout_s_(timeout_s) {
  if (!(timeout_s > 0) || !std::isfinite(timeout_s))
    throw std::invalid_argument(name_ + ": timeout_s = " + std::to_string(timeout_s) + ": must be a number > 0 [s]");
  watchdog_ = std::make_unique<Watchdog>(LoaderFunctions()["ControllerTimeout"]);
}

PyController::PyController(py::object object, std::string name, double timeout_s)
    : PyController(std::move(name), timeout_s) {
  object_ = std::move(object);
  BindMethods();
}

std::unique_ptr<PyController> PyController::Deferred(py::object cls, py::dict options, std::string name,
                                                     double timeout_s) {
  std::unique_ptr<PyController> c(new PyController(std::move(name), timeout_s));
  c->cls_ = std::move(cls);
  c->options_ = std::move(options);
  return c;
}

PyController::~PyController() {
  watchdog_.reset();
  if (!Py_IsInitialized()) {  // interpreter gone: the references cannot be dropped any more
    object_.release(), cls_.release(), options_.release();
    for (auto& [k, m] : methods_) m.release();
    return;
  }
  py::gil_scoped_acquire gil;
  methods_.clear();
  object_ = cls_ = options_ = py::object();
}

py::object PyController::Object() const {
  py::gil_scoped_acquire gil;
  return object_ ? object_ : py::none();
}

void PyController::BindMethods() {
  for (const char* m : {"begin", "on_grasp", "observe", "on_desired_shape", "on_servo_start", "act"}) {
    if (!py::hasattr(object_, m)) continue;
    py::object f = object_.attr(m);
    if (!PyCallable_Check(f.ptr())) throw std::invalid_argument(name_ + ": '" + m + "' is not callable");
    methods_[m] = f;
  }
  if (!methods_.count("act")) throw std::invalid_argument(name_ + ": has no act(t) method (the one required method)");
}

void PyController::Fail(const char* method, const std::string& problem, const std::string& traceback) {
  last_traceback_ = traceback;
  throw PythonControllerError(name_ + ": " + method + ": " + problem, traceback);
}

template <class... Args>
py::object PyController::Call(const char* method, bool optional, Args&&... args) {
  const auto it = methods_.find(method);
  if (it == methods_.end()) {
    if (optional) return py::none();
    Fail(method, "no such method");
  }
  const Clock::time_point t0 = Clock::now();
  watchdog_->Arm(timeout_s_);
  py::object result;
  try {
    result = it->second(std::forward<Args>(args)...);
  } catch (py::error_already_set& e) {
    const bool fired = watchdog_->Disarm();
    auto [problem, tb] = Describe(e);
    if (fired && e.matches(LoaderFunctions()["ControllerTimeout"]))
      problem = "exceeded timeout_s = " + Seconds(timeout_s_) + " (interrupted after " +
                Seconds(std::chrono::duration<double>(Clock::now() - t0).count()) + ")";
    else
      problem = "raised " + problem;
    Fail(method, problem, tb);
  } catch (...) {
    watchdog_->Disarm();
    throw;
  }
  watchdog_->Disarm();
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  if (elapsed > timeout_s_)
    Fail(method, "took " + Seconds(elapsed) + ", over timeout_s = " + Seconds(timeout_s_));
  return result;
}

void PyController::Begin(const ctrl::EpisodeInfo& info) {
  py::gil_scoped_acquire gil;
  num_grippers_ = info.num_grippers;
  py::dict d = InfoToDict(info);
  if (!object_) {  // deferred: __init__(info, options) is part of begin's call
    methods_["__init__"] = cls_;
    object_ = Call("__init__", false, d, options_);
    methods_.erase("__init__");
    BindMethods();
  }
  Call("begin", true, d);
}

void PyController::OnGrasp(const ctrl::Grasp& grasp) {
  py::gil_scoped_acquire gil;
  if (methods_.count("on_grasp")) Call("on_grasp", true, GraspToDict(grasp));
}

ctrl::Report PyController::Observe(const ctrl::Observation& f) {
  py::gil_scoped_acquire gil;
  ctrl::Report rep;
  if (!methods_.count("observe")) return rep;  // no dict to build
  const py::object r = Call("observe", true,
                            ObservationToDict(f.time, f.phase_time, f.phase, f.cloud ? &f.cloud->p_W : nullptr,
                                              f.depth.width, f.depth.height, f.depth.z, f.X_WG));
  auto estimate = [&](const py::handle& v) {
    if (v.is_none()) return;
    if (!py::isinstance<py::float_>(v) && !py::isinstance<py::int_>(v) &&
        !py::hasattr(v, "__float__"))
      Fail("observe", "estimate is a " + std::string(py::str(py::type::handle_of(v).attr("__name__"))) +
                          ", expected a float [m] or None");
    const double e = v.cast<double>();
    if (std::isinf(e)) Fail("observe", "estimate is not finite (" + std::to_string(e) + ")");
    rep.estimate = e;  // NaN = none
  };
  if (r.is_none()) return rep;
  if (!py::isinstance<py::dict>(r)) {
    if (py::isinstance<py::bool_>(r)) Fail("observe", "returned a bool; expected None, a float or a dict");
    estimate(r);
    return rep;
  }
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(r)) {
    const std::string key = py::str(k);
    if (key == "estimate") {
      estimate(v);
    } else if (key == "lost") {
      rep.lost = Truthy(v);
    } else if (key == "status") {
      rep.status = py::str(v);
      if (!IsWord(rep.status, false)) Fail("observe", "status '" + rep.status + "' is not one word [A-Za-z0-9_.-]");
    } else if (key == "reason") {
      rep.reason = py::str(v);
    } else if (key == "diagnostics") {
      rep.diagnostics = DiagnosticsFrom("observe", v);
    } else {
      Fail("observe", "returned the unknown key '" + key + "' (keys: estimate, lost, status, reason, diagnostics)");
    }
  }
  return rep;
}

void PyController::OnDesiredShape() {
  py::gil_scoped_acquire gil;
  Call("on_desired_shape", true);
}

void PyController::OnServoStart() {
  py::gil_scoped_acquire gil;
  Call("on_servo_start", true);
}

ctrl::Action PyController::Act(double time) {
  py::gil_scoped_acquire gil;
  const py::object r = Call("act", false, time);
  ctrl::Action a;
  py::object twists = r;
  if (py::isinstance<py::dict>(r)) {
    twists = py::none();
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(r)) {
      const std::string key = py::str(k);
      if (key == "twists") twists = py::reinterpret_borrow<py::object>(v);
      else if (key == "done") a.done = Truthy(v);
      else if (key == "reason") a.reason = py::str(v);
      else if (key == "diagnostics") a.diagnostics = DiagnosticsFrom("act", v);
      else Fail("act", "returned the unknown key '" + key + "' (keys: twists, done, reason, diagnostics)");
    }
    if (twists.is_none() && a.done) {
      a.twists.assign(static_cast<size_t>(num_grippers_), Twist{});
      return a;
    }
  }
  try {
    a.twists = TwistsFromPython(twists, num_grippers_, "twists");
  } catch (const std::invalid_argument& e) {
    Fail("act", e.what());
  }
  return a;
}

ctrl::Diagnostics PyController::DiagnosticsFrom(const char* method, const py::handle& value) {
  ctrl::Diagnostics d;
  if (value.is_none()) return d;
  if (!py::isinstance<py::dict>(value)) Fail(method, "diagnostics is not a dict {name: float | str}");
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(value)) {
    const std::string name = py::str(k);
    if (!IsWord(name, true)) Fail(method, "diagnostics name '" + name + "' is not [a-z0-9_]");
    if (py::isinstance<py::str>(v)) {
      d.Label(name, py::str(v));
      continue;
    }
    double x;
    try {
      x = v.cast<double>();
    } catch (const py::cast_error&) {
      Fail(method, "diagnostics '" + name + "' is a " + std::string(py::str(py::type::handle_of(v).attr("__name__"))) +
                       ", expected a float or a str");
    }
    if (std::isinf(x)) Fail(method, "diagnostics '" + name + "' is not finite (" + std::to_string(x) + ")");
    if (!std::isnan(x)) d.Set(name, x);  // NaN = not reported this frame
  }
  return d;
}

std::string PythonSourceFile(const py::handle& object) {
  return py::str(LoaderFunctions()["source_file"](object));
}

std::string DescribePythonObject(const py::handle& object) {
  const std::string file = PythonSourceFile(object);
  const py::handle cls = PyType_Check(object.ptr()) ? object : py::handle(py::type::handle_of(object));
  return "python controller " + std::string(py::str(cls.attr("__qualname__"))) + " (" + (file.empty() ? "?" : file) +
         ")";
}

double TimeoutOption(const std::map<std::string, std::string>& options, const std::string& name) {
  const auto it = options.find("timeout_s");
  if (it == options.end()) return PyController::kDefaultTimeout;
  char* end = nullptr;
  const double t = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !(t > 0) || !std::isfinite(t))
    throw std::invalid_argument(name + ": controller.options.timeout_s = " + it->second + ": must be a number > 0 [s]");
  return t;
}

std::unique_ptr<PyController> InstantiatePythonClass(const py::object& cls, const std::string& name,
                                                     const std::map<std::string, std::string>& options) {
  const double timeout = TimeoutOption(options, name);
  py::dict opts = OptionsToDict(options);
  try {
    if (py::bool_(LoaderFunctions()["wants_info"](cls))) return PyController::Deferred(cls, opts, name, timeout);
    return std::make_unique<PyController>(cls(opts), name, timeout);
  } catch (py::error_already_set& e) {
    const auto [problem, tb] = Describe(e);
    throw std::invalid_argument(name + ": __init__(options) raised " + problem + (tb.empty() ? "" : "\n" + tb));
  }
}

std::unique_ptr<PyController> LoadPythonController(const std::string& script, const std::string& class_name,
                                                   const std::map<std::string, std::string>& options) {
  py::gil_scoped_acquire gil;
  const std::string who = "python controller " + class_name + " (" + script + ")";
  TimeoutOption(options, who);  // a bad value fails before the script runs
  py::object cls;
  try {
    cls = LoaderFunctions()["load_class"](script, class_name);
  } catch (py::error_already_set& e) {
    const auto [problem, tb] = Describe(e);
    throw std::invalid_argument(who + ": cannot load it: " + problem + (tb.empty() ? "" : "\n" + tb));
  }
  return InstantiatePythonClass(cls, who, options);
}

void EnsureInterpreter() {
  static std::once_flag once;
  static std::string error;
  std::call_once(once, [] {
    if (Py_IsInitialized()) return;  // e.g. inside the softbench Python module
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;
    config.parse_argv = 0;
    std::error_code ec;
    if (std::filesystem::exists("/usr/bin/python3", ec))
      PyConfig_SetBytesString(&config, &config.program_name, "/usr/bin/python3");
    try {
      py::initialize_interpreter(&config, 0, nullptr, false);
    } catch (const std::exception& e) {
      error = std::string("cannot start the embedded Python interpreter: ") + e.what();
      return;
    }
    try {
      py::module_::import("numpy");
    } catch (py::error_already_set& e) {
      const py::module_ sys = py::module_::import("sys");
      error = "the embedded Python (" + std::string(py::str(sys.attr("executable"))) + ", " +
              std::string(py::str(sys.attr("version"))).substr(0, 6) + ") cannot import numpy (" + e.what() +
              "): install python3-numpy";
    }
    PyEval_SaveThread();  // release the GIL: every call takes it with gil_scoped_acquire
  });
  if (!error.empty()) throw std::runtime_error(error);
}

}  // namespace sb::python
