# Baseline controllers behind the Controller interface: the privileged pose-replay oracle and
# the model-free adaptive-Jacobian servo. Controller code: never links an engine target.
add_library(softbench_baselines
  src/options.cpp
  src/twist_tools.cpp
  src/pose_replay.cpp
  src/feature_sampling.cpp
  src/feature_jacobian.cpp
  src/tracked_points.cpp
  src/adaptive.cpp
)
add_library(softbench::baselines ALIAS softbench_baselines)
target_include_directories(softbench_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_baselines PUBLIC softbench::controller_api PRIVATE softbench::tracking softbench::servo)
softbench_target_defaults(softbench_baselines)
