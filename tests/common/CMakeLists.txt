softbench_add_test(test_common SOURCES test_geometry.cpp LIBS softbench::common)
