softbench_add_test(test_lattice SOURCES test_lattice.cpp LIBS softbench::lattice)
