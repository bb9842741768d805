# The Python API (optional: skipped with a message when pybind11 or Python's development files
# are missing; Debian packages pybind11-dev python3-pybind11 python3-dev python3-numpy).
#   softbench_python_controller  PyController: a Python object behind sb::ctrl::Controller
#   softbench_python_embed       the bench's `python` controller (embedded interpreter, script by path)
#   softbench_python_module      the `softbench` package in ${CMAKE_BINARY_DIR}/python:
#                                  PYTHONPATH=build/python /usr/bin/python3 -c "import softbench"
#   softbench_python_overhead    per-frame cost of a Python controller vs a C++ one
#
# Debian's interpreter, never one that happens to be first on PATH (e.g. a pyenv build without
# NumPy): the module and the embedded interpreter must be the Python whose dist-packages hold NumPy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the softbench Python API")
endif()
if(DEFINED Python_EXECUTABLE)
  set(PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE FILEPATH "Python for pybind11 (same as Python_EXECUTABLE)")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module Development.Embed)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "softbench python: skipped (needs pybind11-dev and python3-dev; Python found: ${Python_FOUND}, "
                 "pybind11 found: ${pybind11_FOUND}); install them with scripts/install-deps.sh")
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT numpy_rc EQUAL 0)
  message(WARNING "softbench python: ${Python_EXECUTABLE} cannot import numpy (install python3-numpy); "
                  "Python controllers will fail at run time")
endif()
message(STATUS "softbench python: ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")

# Static libraries linked into the extension module must be position independent (-fPIC instead
# of the default -fPIE: same code but for interposable global symbols, which
# -fno-semantic-interposition rules out again, so inlining is as before).
function(softbench_python_pic tgt)
  if(NOT TARGET ${tgt})
    return()
  endif()
  get_target_property(aliased ${tgt} ALIASED_TARGET)
  if(aliased)
    set(tgt ${aliased})
  endif()
  get_target_property(imported ${tgt} IMPORTED)
  get_property(seen GLOBAL PROPERTY softbench_python_pic_${tgt})
  if(imported OR seen)
    return()
  endif()
  set_property(GLOBAL PROPERTY softbench_python_pic_${tgt} ON)
  get_target_property(type ${tgt} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(deps ${tgt} INTERFACE_LINK_LIBRARIES)
  else()
    if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
      set_property(TARGET ${tgt} PROPERTY POSITION_INDEPENDENT_CODE ON)
      target_compile_options(${tgt} PRIVATE -fno-semantic-interposition)
    endif()
    get_target_property(deps ${tgt} LINK_LIBRARIES)
  endif()
  foreach(dep IN LISTS deps)
    softbench_python_pic(${dep})
  endforeach()
endfunction()

# Executables that link a Python caller need libpython; the extension module must not (the
# python3 process that imports it provides the interpreter).
set(embed_libs "$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:pybind11::embed>")

add_library(softbench_python_controller STATIC src/convert.cpp src/py_controller.cpp)
target_include_directories(softbench_python_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src
                                                              ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_python_controller PUBLIC softbench::controller_api pybind11::pybind11 Threads::Threads
                                                         ${embed_libs})
set_target_properties(softbench_python_controller PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
softbench_target_defaults(softbench_python_controller)

# The bench links this when it is built (top-level CMakeLists.txt) and registers
# sb::python::MakePythonController as the `python` controller.
add_library(softbench_python_embed STATIC src/embed.cpp)
target_include_directories(softbench_python_embed PRIVATE ${PROJECT_SOURCE_DIR}/bench/include)
target_link_libraries(softbench_python_embed PUBLIC softbench_python_controller)
set_target_properties(softbench_python_embed PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
softbench_target_defaults(softbench_python_embed)

add_executable(softbench_python_overhead bench/py_overhead.cpp)
target_link_libraries(softbench_python_overhead PRIVATE softbench_python_controller)
target_compile_definitions(softbench_python_overhead PRIVATE
  SOFTBENCH_PYTHON_OVERHEAD_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/trivial_controller.py")
softbench_target_defaults(softbench_python_overhead)

# The package: build/python/softbench/{__init__.py, _softbench.cpython-*.so}.
set(SOFTBENCH_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the built softbench package")
option(SOFTBENCH_PYTHON_MODULE "Build the softbench Python module (compiles the bench's libraries with -fPIC)" ON)
if(SOFTBENCH_PYTHON_MODULE AND TARGET softbench_bench)
  pybind11_add_module(softbench_python_module MODULE NO_EXTRAS src/module.cpp)
  target_link_libraries(softbench_python_module PRIVATE softbench::bench softbench_python_controller)
  target_link_options(softbench_python_module PRIVATE -Wl,--exclude-libs,ALL)
  set_target_properties(softbench_python_module PROPERTIES OUTPUT_NAME _softbench
                        LIBRARY_OUTPUT_DIRECTORY ${SOFTBENCH_PYTHON_DIR}/softbench)
  softbench_target_defaults(softbench_python_module)
  softbench_python_pic(softbench_bench)
  configure_file(softbench/__init__.py ${SOFTBENCH_PYTHON_DIR}/softbench/__init__.py COPYONLY)
endif()
