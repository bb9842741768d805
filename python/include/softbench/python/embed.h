#pragma once
/// The `python` controller of the bench: a Python class loaded from a script, run inside the
/// softbench process by an embedded interpreter.
///
///   softbench run T2.1 --set controller.name=python --set controller.script=FILE.py
///                      [--set controller.class=Name] [--set controller.options.KEY=VALUE ...]
///
/// This header has no Python or pybind11 types in it, so the bench can include it anywhere.
#include <memory>

namespace sb::ctrl {
class Controller;
}
namespace sb::bench {
struct Scenario;
}

namespace sb::python {

/// Starts the embedded interpreter on first use (Debian's /usr/bin/python3 with its NumPy; see
/// py_controller.h EnsureInterpreter), loads s.controller.script, instantiates
/// s.controller.class_name with the options dict (s.controller.options: int/float where they
/// parse, else str; `timeout_s` [s] is the per-call limit, default 5) and wraps it.
/// Throws std::invalid_argument for an empty script, a script or class that does not load, or a
/// failing __init__ (the message names the script and the class, the Python traceback follows
/// on the next lines); std::runtime_error when the interpreter or NumPy cannot start.
std::unique_ptr<ctrl::Controller> MakePythonController(const bench::Scenario& s);

}  // namespace sb::python
