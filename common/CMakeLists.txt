add_library(softbench_common
  src/check.cpp
  src/geometry.cpp
  src/camera.cpp
  src/object_kinds.cpp
  src/cpu_features.cpp
)
add_library(softbench::common ALIAS softbench_common)
target_include_directories(softbench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_common PUBLIC Eigen3::Eigen)
softbench_target_defaults(softbench_common)
