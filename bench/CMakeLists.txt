# Bench: the only module that knows every other one.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/CMakeLists.txt)
  add_subdirectory(src)
endif()
# Stage kernels on synthetic inputs and the micro-benchmark program softbench_micro.
if(TARGET softbench::tracking AND TARGET softbench::servo)
  add_subdirectory(micro)
endif()
