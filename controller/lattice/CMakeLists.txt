# Lattice model (paper §III) and the ARAP core shared by tracking, Jacobians and planner.
add_library(softbench_lattice
  src/lattice.cpp
  src/arap.cpp
  src/fixed_elimination.cpp
  src/rotation_fit.cpp
  src/sparse_backend.cpp
  src/sparse_backend_suitesparse.cpp
)
add_library(softbench::lattice ALIAS softbench_lattice)
target_include_directories(softbench_lattice PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_lattice PUBLIC softbench::common Eigen3::Eigen PRIVATE softbench::suitesparse)
softbench_target_defaults(softbench_lattice)
