softbench_add_test(test_tracking SOURCES test_tracking_stages.cpp test_tracker.cpp LIBS softbench::tracking)
# The object fixtures are shared with the lattice tests.
target_include_directories(test_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../lattice)
