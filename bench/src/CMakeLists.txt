# softbench::bench — scenarios, episodes, metrics, results; and the `softbench` CLI.
set(SOFTBENCH_BENCH_SOURCES
  scenario.cpp
  results_io.cpp
  provenance.cpp
  catalogue.cpp
  controller_catalogue.cpp
  episode_common.cpp
  suite.cpp
  process_pool.cpp
  sweep.cpp
  sweep_table.cpp
  commands.cpp
  jacobians_cmd.cpp
)
# Parts that need the engine / controller modules are added as those targets appear, so this
# file stays valid while the other modules are being written.
set(SOFTBENCH_BENCH_LIBS softbench::common softbench::controller_api softbench::yaml softbench::json softbench::fmt Threads::Threads)
if(TARGET softbench::sim)
  list(APPEND SOFTBENCH_BENCH_SOURCES demo_sag.cpp)
  list(APPEND SOFTBENCH_BENCH_LIBS softbench::sim)
else()
  list(APPEND SOFTBENCH_BENCH_SOURCES demo_sag_stub.cpp)
endif()
# PCD files: pcd_io.cpp is the bench's only PCL translation unit, pcd_io_off.cpp its stand-in
# without PCL (recording commands then refuse with a message).
if(SOFTBENCH_WITH_PCL)
  list(APPEND SOFTBENCH_BENCH_SOURCES pcd_io.cpp)
else()
  list(APPEND SOFTBENCH_BENCH_SOURCES pcd_io_off.cpp)
endif()
set(SOFTBENCH_HAVE_EPISODES OFF)
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/episode.cpp)
  set(SOFTBENCH_HAVE_EPISODES ON)
  list(APPEND SOFTBENCH_BENCH_SOURCES episode.cpp episode_runner.cpp episode_scene.cpp steps_table.cpp
       controller_factories.cpp figures.cpp)
  list(APPEND SOFTBENCH_BENCH_SOURCES sim_jacobian.cpp jacobian_same_point.cpp)
  # Recordings (`run --save-clouds`, `track`, docs/recordings.md).
  list(APPEND SOFTBENCH_BENCH_SOURCES recording_writer.cpp track_recording.cpp)
  list(APPEND SOFTBENCH_BENCH_LIBS softbench::render softbench::tracking softbench::servo softbench::arap softbench::baselines)
else()
  list(APPEND SOFTBENCH_BENCH_SOURCES episode_stub.cpp)
endif()

add_library(softbench_bench ${SOFTBENCH_BENCH_SOURCES})
add_library(softbench::bench ALIAS softbench_bench)
target_include_directories(softbench_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(softbench_bench PUBLIC ${SOFTBENCH_BENCH_LIBS})
if(SOFTBENCH_WITH_PCL)
  target_link_libraries(softbench_bench PRIVATE softbench::pcl)
endif()
softbench_target_defaults(softbench_bench)
# `softbench perf`; its stage kernels are bench/micro's softbench_perf_stages.
if(SOFTBENCH_HAVE_EPISODES)
  target_sources(softbench_bench PRIVATE perf_cmd.cpp)
  target_link_libraries(softbench_bench PUBLIC softbench_perf_stages)
endif()

# Provenance: the sha + dirty flag the binary was BUILT from (generated/build_info.h, see
# cmake/SoftbenchBuildInfo.cmake); the run-time `git` call in provenance.cpp adds the source
# tree's HEAD when the run starts.
softbench_use_build_info(softbench_bench)
set_source_files_properties(provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "SOFTBENCH_VERSION=\"${PROJECT_VERSION}\";SOFTBENCH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";SOFTBENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
target_compile_definitions(softbench_bench PUBLIC $<$<BOOL:${SOFTBENCH_HAVE_EPISODES}>:SOFTBENCH_HAVE_EPISODES=1>)

add_executable(softbench main.cpp)
target_link_libraries(softbench PRIVATE softbench::bench softbench::cli11)
softbench_target_defaults(softbench)
set_target_properties(softbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
