softbench_add_test(test_render
  SOURCES test_depth_renderer.cpp test_d435_noise.cpp test_figure_export.cpp
  LIBS softbench::render)

# Micro-benchmark (not a timed test): medians of each camera stage over --frames frames.
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE softbench::render)
softbench_target_defaults(render_bench)
add_test(NAME render_bench_smoke COMMAND render_bench --frames 5)
set_tests_properties(render_bench_smoke PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
