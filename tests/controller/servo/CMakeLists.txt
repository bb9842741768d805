softbench_add_test(test_servo
  SOURCES test_arap.cpp test_arap_hessian.cpp test_jacobians.cpp test_partition_grasp.cpp test_control.cpp test_planner.cpp
  LIBS softbench::servo)
