softbench_add_test(test_bench
  SOURCES test_scenario.cpp test_results_io.cpp test_suite.cpp
  LIBS softbench::bench)
target_compile_definitions(test_bench PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

# Smoke run through the CLI (CONVENTIONS §14): a shortened scenario end to end (or `demo sag
# --quick` while the episode runner is not built), then check the result files exist and parse.
add_test(NAME bench_cli_smoke
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.1.yaml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
set_tests_properties(bench_cli_smoke PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# Determinism (issue 8): the same scenario + seed twice → identical results, timings aside.
add_test(NAME bench_determinism
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/determinism
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.3.yaml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/determinism.cmake)
set_tests_properties(bench_determinism PROPERTIES LABELS slow ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
