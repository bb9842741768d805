#pragma once
/// PyController: a controller written in Python behind the C++ controller interface
/// (controller/api/include/softbench/controller/controller.h).
///
/// The Python object provides `act(t)` and, optionally, `begin(info)`, `on_grasp(grasp)`,
/// `observe(obs)`, `on_desired_shape()`, `on_servo_start()` (the dicts are described in
/// convert.h). Return values:
///   observe → None | float (its estimate of the error to the desired shape [m]) |
///             dict {estimate, lost, status, reason, diagnostics: {name: float | str}}
///   act     → G×6 array-like ([vx vy vz wx wy wz] per gripper, world frame [m/s, rad/s]) |
///             dict {twists, done, reason, diagnostics}  (twists may be left out when done)
///
/// Containment: every call runs under a wall-time limit (timeout_s, per call). A Python
/// exception, a call over the limit, a non-finite or mis-shaped twist array or a wrong number
/// of twists throws PythonControllerError: its what() is one line naming the controller (class
/// and script), the method and the problem, followed by the Python traceback when there is one
/// (also in traceback()). A controller that runs pure-Python code past the limit is interrupted
/// (an asynchronous exception); one that blocks inside C code (time.sleep, a long NumPy call)
/// is reported when the call returns. No twist that leaves Act is non-finite.
///
/// Threads: every method takes the GIL itself (pybind11 gil_scoped_acquire), so the bench may
/// call from any thread, with or without the GIL. The Python interpreter must be running.
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <pybind11/pybind11.h>

#include "softbench/controller/controller.h"

namespace sb::python {

namespace py = pybind11;

/// A failure of the Python side; what() = first line + "\n" + traceback (when any).
class PythonControllerError : public std::runtime_error {
 public:
  PythonControllerError(const std::string& message, std::string traceback);
  const std::string& traceback() const { return traceback_; }

 private:
  std::string traceback_;
};

class Watchdog;

// Hidden like pybind11's own types, which it holds (one copy per binary; nothing exports it).
class __attribute__((visibility("hidden"))) PyController final : public ctrl::Controller {
 public:
  static constexpr double kDefaultTimeout = 5.0;  ///< [s] per call

  /// Wraps an instance (GIL held by the caller). `name` says which controller it is in
  /// messages, e.g. "python controller Proportional (examples/python/proportional.py)".
  /// Throws std::invalid_argument when `object` has no callable `act` or timeout_s <= 0.
  PyController(py::object object, std::string name, double timeout_s = kDefaultTimeout);
  /// Deferred construction: `cls(info, options)` is called in Begin (for classes whose
  /// __init__ takes the episode info).
  static std::unique_ptr<PyController> Deferred(py::object cls, py::dict options, std::string name,
                                                double timeout_s = kDefaultTimeout);
  ~PyController() override;

  void Begin(const ctrl::EpisodeInfo& info) override;
  void OnGrasp(const ctrl::Grasp& grasp) override;
  ctrl::Report Observe(const ctrl::Observation& frame) override;
  void OnDesiredShape() override;
  void OnServoStart() override;
  ctrl::Action Act(double time) override;

  const std::string& Name() const { return name_; }
  /// The traceback of the last failure ("" if none).
  const std::string& LastTraceback() const { return last_traceback_; }
  /// The wrapped Python object (None before Begin for a deferred construction).
  py::object Object() const;

 private:
  PyController(std::string name, double timeout_s);
  /// Calls `method(args...)` on the object under the time limit; converts failures.
  /// Returns None when the object has no such method (optional ones only).
  template <class... Args>
  py::object Call(const char* method, bool optional, Args&&... args);
  [[noreturn]] void Fail(const char* method, const std::string& problem, const std::string& traceback = "");
  void BindMethods();
  ctrl::Diagnostics DiagnosticsFrom(const char* method, const py::handle& value);

  std::string name_;
  double timeout_s_;
  py::object object_, cls_, options_;
  std::map<std::string, py::object> methods_;  ///< bound methods found on the object
  int num_grippers_ = 0;
  std::string last_traceback_;
  std::unique_ptr<Watchdog> watchdog_;
};

/// Loads `class_name` from the Python file `script` (importlib, as module
/// "softbench_user_<stem>"; the script's folder is put on sys.path) and instantiates it with
/// the options dict (OptionsToDict: int/float where they parse, else str; `timeout_s` sets the
/// per-call limit and is passed on too). A class whose __init__ takes (info, options) is
/// instantiated in Begin instead. Takes the GIL; the interpreter must be running.
/// Throws std::invalid_argument naming the script and the class for a missing file, a script
/// that fails to import, a missing class, a failing __init__ or a bad timeout_s.
std::unique_ptr<PyController> LoadPythonController(const std::string& script, const std::string& class_name,
                                                   const std::map<std::string, std::string>& options);

/// Instantiates the Python class `cls` as LoadPythonController does (GIL held by the caller);
/// `name` for messages. Throws std::invalid_argument for a failing __init__ or a bad timeout_s.
std::unique_ptr<PyController> InstantiatePythonClass(const py::object& cls, const std::string& name,
                                                     const std::map<std::string, std::string>& options);

/// The per-call limit in `options` (key timeout_s [s], > 0), else PyController::kDefaultTimeout.
/// Throws std::invalid_argument naming `name` for a bad value.
double TimeoutOption(const std::map<std::string, std::string>& options, const std::string& name);

/// "python controller <class> (<file>)" for an instance or a class (file from inspect, "?" if
/// unknown).
/// GIL held by the caller.
std::string DescribePythonObject(const py::handle& object);
/// Where the instance's class (or the class itself) was defined ("" if unknown). GIL held by the caller.
std::string PythonSourceFile(const py::handle& object);

/// Starts the embedded interpreter if none is running in this process (once; thread-safe) and
/// leaves the GIL released: Debian's Python (program name /usr/bin/python3 when it exists, so
/// its dist-packages NumPy is found), the environment honoured (PYTHONPATH), no signal
/// handlers installed (the bench keeps its own SIGINT/SIGTERM handling). Never finalised.
/// Throws std::runtime_error when the interpreter fails to start or NumPy does not import.
void EnsureInterpreter();

}  // namespace sb::python
