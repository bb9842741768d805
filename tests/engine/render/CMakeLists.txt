softbench_add_test(test_render
  SOURCES test_depth_renderer.cpp test_d435_noise.cpp test_figure_export.cpp
  LIBS softbench::render)
