# softbench::render — OSMesa depth camera, D435 noise model, point clouds, figure renders.
# OSMesa, PCL and stb stay PRIVATE: no GL/PCL/stb type appears in a public header.
# PCL is included by export_pcl.cpp only (a PCL TU costs seconds and ~0.5 GB to compile);
# without PCL (SOFTBENCH_WITH_PCL=OFF) export_pcl_off.cpp's functions throw saying so.
add_library(softbench_render
  src/gl_context.cpp
  src/depth_renderer.cpp
  src/primitives.cpp
  src/back_projection.cpp
  src/d435_noise.cpp
  src/figure_renderer.cpp
  src/depth_camera.cpp
  src/export_png.cpp
)
add_library(softbench::render ALIAS softbench_render)
target_include_directories(softbench_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_render PUBLIC softbench::common PRIVATE softbench::osmesa softbench::stb)
if(SOFTBENCH_WITH_PCL)
  target_sources(softbench_render PRIVATE src/export_pcl.cpp)
  target_link_libraries(softbench_render PRIVATE softbench::pcl)
else()
  target_sources(softbench_render PRIVATE src/export_pcl_off.cpp)
endif()
softbench_target_defaults(softbench_render)
# The noise pass is the camera's hottest CPU loop. The project builds at -O2, where GCC 12's
# vectoriser uses its "very cheap" cost model and leaves this loop scalar; the dynamic cost model
# (what -O3 would use) plus -fno-trapping-math (so selects can be if-converted; we never enable
# FP exceptions) vectorises it. Measured, thread-CPU medians at 424×240: 2.0 ms plain -O2,
# 0.82 ms with these two flags (-O3 gave 0.81 ms).
set_source_files_properties(src/d435_noise.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic;-fno-trapping-math")
