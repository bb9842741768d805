softbench_add_test(test_servo
  SOURCES test_arap.cpp test_arap_hessian.cpp test_jacobians.cpp test_partition_grasp.cpp test_control.cpp test_planner.cpp test_exact_solver.cpp test_supernodal_cholesky.cpp test_jacobian_probe.cpp
  LIBS softbench::servo softbench::arap)

# Micro-benchmark (servo_bench) and its smoke run.
add_executable(servo_bench servo_bench.cpp)
target_link_libraries(servo_bench PRIVATE softbench::servo)
target_include_directories(servo_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
softbench_target_defaults(servo_bench)
add_test(NAME servo_bench_smoke COMMAND servo_bench --smoke)
set_tests_properties(servo_bench_smoke PROPERTIES LABELS quick)
