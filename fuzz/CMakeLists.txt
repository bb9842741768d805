# libFuzzer targets for the input parsers. Built only with -DSOFTBENCH_FUZZ=ON and
# clang (preset `fuzz`, or scripts/fuzz.sh): the top-level CMakeLists then configures just
# common + these targets, compiling the Bullet-free bench sources (scenario, suite, catalogue,
# results IO, provenance) with -fsanitize=fuzzer,address,undefined.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SOFTBENCH_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
set(SB_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(SB_BENCH ${PROJECT_SOURCE_DIR}/bench/src)
add_library(softbench_bench_parsers STATIC
  ${SB_BENCH}/scenario.cpp ${SB_BENCH}/suite.cpp ${SB_BENCH}/catalogue.cpp ${SB_BENCH}/controller_catalogue.cpp ${SB_BENCH}/results_io.cpp
  ${SB_BENCH}/provenance.cpp ${SB_BENCH}/episode_common.cpp ${SB_BENCH}/episode_stub.cpp)
# Optional parts (present once the suite/sweep runners split them out).
option(SOFTBENCH_FUZZ_SWEEP "Also build fuzz_sweep (bench/src/sweep.cpp)" ON)
set(SB_OPTIONAL process_pool.cpp)
if(SOFTBENCH_FUZZ_SWEEP)
  list(APPEND SB_OPTIONAL sweep.cpp sweep_table.cpp)
endif()
foreach(src ${SB_OPTIONAL})
  if(EXISTS ${SB_BENCH}/${src})
    target_sources(softbench_bench_parsers PRIVATE ${SB_BENCH}/${src})
  endif()
endforeach()
target_include_directories(softbench_bench_parsers PUBLIC ${PROJECT_SOURCE_DIR}/bench/include
                                                         ${PROJECT_SOURCE_DIR}/controller/api/include)
target_link_libraries(softbench_bench_parsers PUBLIC softbench::common softbench::yaml softbench::json softbench::fmt Threads::Threads)
target_compile_options(softbench_bench_parsers PRIVATE ${SB_FUZZ_FLAGS})
target_compile_options(softbench_common PRIVATE ${SB_FUZZ_FLAGS})
set_source_files_properties(${SB_BENCH}/provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "SOFTBENCH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";SOFTBENCH_BUILD_TYPE=\"fuzz\"")
softbench_target_defaults(softbench_bench_parsers)
softbench_use_build_info(softbench_bench_parsers)  # provenance.cpp includes build_info.h

set(SB_FUZZ_TARGETS fuzz_scenario fuzz_suite)
if(SOFTBENCH_FUZZ_SWEEP AND EXISTS ${SB_BENCH}/sweep.cpp)
  list(APPEND SB_FUZZ_TARGETS fuzz_sweep)
endif()
foreach(t ${SB_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE softbench_bench_parsers)
  target_compile_options(${t} PRIVATE ${SB_FUZZ_FLAGS})
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  softbench_target_defaults(${t})
endforeach()
