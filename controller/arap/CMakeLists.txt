# The paper's controller behind the bench's Controller interface: the lattice/ARAP tracker
# (controller/tracking), the shape servo and planner (controller/servo). Never links engine targets.
add_library(softbench_arap src/arap_controller.cpp src/arap_region.cpp src/jacobian_probe.cpp)
add_library(softbench::arap ALIAS softbench_arap)
target_include_directories(softbench_arap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_arap PUBLIC softbench::controller_api softbench::tracking softbench::servo)
softbench_target_defaults(softbench_arap)
