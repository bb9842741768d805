softbench_add_test(test_lattice SOURCES test_lattice.cpp test_fixed_elimination.cpp LIBS softbench::lattice)
