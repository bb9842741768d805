softbench_add_test(test_servo
  SOURCES test_arap.cpp test_arap_hessian.cpp
  LIBS softbench::servo)
