# The controller interface (header only): the seam between the bench and every controller.
# Depends on softbench::common only, so a controller written against it never sees the engine.
add_library(softbench_controller_api INTERFACE)
add_library(softbench::controller_api ALIAS softbench_controller_api)
target_include_directories(softbench_controller_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softbench_controller_api INTERFACE softbench::common)
