cmake_minimum_required(VERSION 3.25)
project(softbench VERSION 0.1.0 LANGUAGES C CXX)

# softbench: Bullet soft bodies as ground truth, an OSMesa depth camera, and the
# lattice/ARAP tracking + shape-servoing controller of Shetab-Bushehri et al. (T-RO 2023).
#
# Module graph (enforced by the link graph):
#   softbench::common      value types shared by everyone (clouds, poses, twists, intrinsics)
#   softbench::sim         Bullet soft-body ground truth         -> common
#   softbench::render      OSMesa depth camera + D435 noise       -> common
#   softbench::lattice     lattice model + ARAP core              -> common      (never engine)
#   softbench::tracking    the paper's tracking pipeline          -> lattice     (never engine)
#   softbench::servo       Jacobians, control law, planner        -> lattice     (never engine)
#   softbench::controller_api  the Controller interface           -> common      (header only)
#   softbench::arap        the paper's controller behind it       -> tracking, servo
#   softbench::baselines   pose-replay, adaptive                  -> tracking, servo
#   softbench::bench       episodes, scenarios, metrics, results  -> everything
#   softbench              the CLI executable                     -> bench
#   python/                the `softbench` Python package and the `python` controller (pybind11)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 and no -g: the CI budget is 2 cores (PCL/Bullet TUs are heavy; -g costs +65 %).
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)

option(SOFTBENCH_BUILD_TESTS "Build the Catch2 test suite" ON)
# PCL (libpcl-dev, ~550 Debian packages with VTK, Qt and Boost) reads and writes PCD files:
# recordings (`run --save-clouds`, `track`, docs/recordings.md) and render's PCD / 16-bit PNG
# export. OFF builds everything else; those commands then refuse with a message.
option(SOFTBENCH_WITH_PCL "PCD files through PCL: recordings and the camera's file export" ON)
# Fuzzing (fuzz/): a clang-only configuration of just the input parsers.
option(SOFTBENCH_FUZZ "Build only the libFuzzer targets in fuzz/ (needs clang; see scripts/fuzz.sh)" OFF)
if(SOFTBENCH_FUZZ)
  set(SOFTBENCH_BUILD_TESTS OFF)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SoftbenchDeps)
include(SoftbenchWarnings)
include(SoftbenchBuildInfo)

add_subdirectory(common)
if(SOFTBENCH_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(engine)
add_subdirectory(controller)
add_subdirectory(bench)
# The Python API (python/): skips itself with a message without pybind11 / python3-dev.
add_subdirectory(python)
if(TARGET softbench_python_embed)
  target_link_libraries(softbench_bench PUBLIC softbench_python_embed)
  target_compile_definitions(softbench_bench PRIVATE SOFTBENCH_HAVE_PYTHON=1)
endif()

if(SOFTBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
