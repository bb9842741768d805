#include "softbench/python/embed.h"

#include <stdexcept>

#include "py_controller.h"
#include "softbench/bench/scenario.h"

namespace sb::python {

std::unique_ptr<ctrl::Controller> MakePythonController(const bench::Scenario& s) {
  if (s.controller.script.empty())
    throw std::invalid_argument(s.name + ": controller.name = python needs controller.script = FILE.py");
  EnsureInterpreter();
  return LoadPythonController(s.controller.script, s.controller.class_name, s.controller.options);
}

}  // namespace sb::python
