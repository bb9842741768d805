# The paper's tracking pipeline (§IV). Sees only what a robot sees: the cloud in W, the
# camera centre/pose, the gripper poses and the rest cloud p^u. Never links engine targets.
add_library(softbench_tracking
  src/neighbour_index.cpp
  src/point_grid.cpp
  src/cloud_filter.cpp
  src/surface_normals.cpp
  src/rigid_icp.cpp
  src/correspondences.cpp
  src/anderson.cpp
  src/lattice_fit.cpp
  src/tracker.cpp
)
add_library(softbench::tracking ALIAS softbench_tracking)
target_include_directories(softbench_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_tracking PUBLIC softbench::lattice PRIVATE softbench::nanoflann)
softbench_target_defaults(softbench_tracking)
