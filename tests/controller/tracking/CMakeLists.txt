softbench_add_test(test_tracking SOURCES test_tracking_stages.cpp test_tracker.cpp test_point_grid.cpp LIBS softbench::tracking)
# The object fixtures are shared with the lattice tests.
target_include_directories(test_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../lattice)

# Micro-benchmark (a separate program, never a timed test); a tiny run is a smoke test.
add_executable(tracking_bench tracking_bench.cpp)
target_link_libraries(tracking_bench PRIVATE softbench::tracking)
target_include_directories(tracking_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../lattice)
softbench_target_defaults(tracking_bench)
add_test(NAME tracking_bench_smoke COMMAND tracking_bench --smoke)
set_tests_properties(tracking_bench_smoke PROPERTIES LABELS quick)

# Ground truth against the engine (Bullet + OSMesa camera): tests may link the engine.
if(TARGET softbench::sim AND TARGET softbench::render)
  softbench_add_test(test_tracking_ground_truth SOURCES test_tracking_ground_truth.cpp
                     LIBS softbench::tracking softbench::sim softbench::render)
endif()
# The representation floor on the same ground truth (least squares / ARAP fits of the true points).
if(TARGET softbench::sim AND TARGET softbench::render)
  softbench_add_test(test_tracking_floor SOURCES test_tracking_floor.cpp
                     LIBS softbench::tracking softbench::sim softbench::render)
endif()
# The flip-flop kernels (rotation fit, right-hand side, solve) against dense references.
softbench_add_test(test_lattice_fit_kernels SOURCES test_lattice_fit_kernels.cpp LIBS softbench::tracking)
target_include_directories(test_lattice_fit_kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../lattice)
