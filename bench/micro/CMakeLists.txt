# Per-stage kernels on synthetic inputs (shared with `softbench perf`) and the micro-benchmark
# program softbench_micro. Needs only the controller modules.
add_library(softbench_perf_stages STATIC stages.cpp)
add_library(softbench::perf_stages ALIAS softbench_perf_stages)
target_include_directories(softbench_perf_stages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(softbench_perf_stages PUBLIC softbench::tracking softbench::servo)
softbench_target_defaults(softbench_perf_stages)

add_executable(softbench_micro micro_main.cpp)
target_link_libraries(softbench_micro PRIVATE softbench::perf_stages)
softbench_target_defaults(softbench_micro)
set_target_properties(softbench_micro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
