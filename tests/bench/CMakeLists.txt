softbench_add_test(test_bench
  SOURCES test_scenario.cpp test_results_io.cpp test_suite.cpp
  LIBS softbench::bench)
target_compile_definitions(test_bench PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

# Smoke run through the CLI: a shortened scenario end to end (or `demo sag
# --quick` while the episode runner is not built), then check the result files exist and parse.
add_test(NAME bench_cli_smoke
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.1.yaml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
set_tests_properties(bench_cli_smoke PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# Suites pass their per-episode timeout to `run --timeout` (status timeout, files kept).
add_test(NAME bench_suite_timeout
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/suite_timeout
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/suite_timeout.cmake)
set_tests_properties(bench_suite_timeout PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# Determinism: the same scenario + seed twice → identical results, timings aside.
add_test(NAME bench_determinism
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/determinism
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.3.yaml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/determinism.cmake)
set_tests_properties(bench_determinism PROPERTIES LABELS slow ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# Shape figures and the wall-time cap: PNGs written / switched off, --timeout status.
add_test(NAME bench_figures_timeout
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/figures_timeout
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.1.yaml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/figures_timeout.cmake)
set_tests_properties(bench_figures_timeout PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# `softbench resolve` prints what a run writes as scenario.resolved.yaml.
add_test(NAME bench_resolve_matches_run
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/resolve_matches_run
                 -DASSETS=${PROJECT_SOURCE_DIR}/assets/scenarios -P ${CMAKE_CURRENT_SOURCE_DIR}/resolve_matches_run.cmake)
set_tests_properties(bench_resolve_matches_run PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# The bench's "sim" Jacobian (needs the engine and controller; private header in bench/src).
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo)
  softbench_add_test(test_sim_jacobian SOURCES test_sim_jacobian.cpp LIBS softbench::bench)
  # The Controller interface on short real episodes: order, inputs, containment, scoring, Env.
  softbench_add_test(test_controller_contract SOURCES test_controller_contract.cpp LIBS softbench::bench)
  target_compile_definitions(test_controller_contract PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  softbench_add_test(test_baseline_controllers SOURCES test_baseline_controllers.cpp LIBS softbench::bench)
  target_compile_definitions(test_baseline_controllers PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  target_include_directories(test_sim_jacobian PRIVATE ${PROJECT_SOURCE_DIR}/bench/src)
  # Recordings: PCD round trips; run --save-clouds then `track` gives the live lattice exactly.
  if(SOFTBENCH_WITH_PCL)
    softbench_add_test(test_recording SOURCES test_recording.cpp LIBS softbench::bench)
    target_compile_definitions(test_recording PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
    target_include_directories(test_recording PRIVATE ${PROJECT_SOURCE_DIR}/bench/src)
  endif()
  # `softbench jacobians` like with like: same-point references, flagged references, dump round trip.
  softbench_add_test(test_jacobian_study SOURCES test_jacobian_study.cpp LIBS softbench::bench)
  target_include_directories(test_jacobian_study PRIVATE ${PROJECT_SOURCE_DIR}/bench/src)
  target_compile_definitions(test_jacobian_study PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  # `softbench jacobians` end to end: jacobians.json keys, no NaN, exact ≈ numeric, paper farther.
  add_test(NAME bench_jacobians_smoke
           COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/jacobians
                   -DSCENARIO=${PROJECT_SOURCE_DIR}/assets/scenarios/T2.1.yaml
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/jacobians_smoke.cmake)
  set_tests_properties(bench_jacobians_smoke PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
endif()

# Speed and scaling: the perf kernels, the micro-benchmark's tiny run, and
# `softbench perf --quick` (perf.json keys, no NaN). Timings are reported, never asserted.
if(TARGET softbench_perf_stages)
  softbench_add_test(test_perf SOURCES test_perf.cpp LIBS softbench_perf_stages)
  add_test(NAME softbench_micro_smoke COMMAND softbench_micro --smoke)
  set_tests_properties(softbench_micro_smoke PROPERTIES LABELS quick)
endif()
if(TARGET softbench_perf_stages AND TARGET softbench::sim AND TARGET softbench::render)
  add_test(NAME bench_perf_smoke
           COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/perf_smoke
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/perf_smoke.cmake)
  set_tests_properties(bench_perf_smoke PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
endif()

# Sweeps and interrupted suites/sweeps.
softbench_add_test(test_bench_sweep SOURCES test_sweep.cpp LIBS softbench::bench)
target_compile_definitions(test_bench_sweep PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
add_test(NAME bench_sweep_shard_merge
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_shard
                 -DSWEEP=${PROJECT_SOURCE_DIR}/assets/sweeps/smoke.yaml -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_shard.cmake)
add_test(NAME bench_sweep_kill_resume
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sweep_resume
                 -DSWEEP=${PROJECT_SOURCE_DIR}/assets/sweeps/smoke.yaml -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_resume.cmake)
add_test(NAME bench_suite_kill_resume
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/suite_kill
                 -DSUITE=${CMAKE_CURRENT_SOURCE_DIR}/suite_kill.yaml -P ${CMAKE_CURRENT_SOURCE_DIR}/suite_kill_resume.cmake)
set_tests_properties(bench_sweep_shard_merge bench_sweep_kill_resume bench_suite_kill_resume PROPERTIES LABELS slow
                     ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# Reliability: the bad-input table (every input class, every numeric family) and
# runtime faults recorded as statuses (short real episodes; the servo fed a broken Jacobian).
softbench_add_test(test_bad_input SOURCES test_bad_input.cpp LIBS softbench::bench)
target_compile_definitions(test_bad_input PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo)
  softbench_add_test(test_runtime_faults SOURCES test_runtime_faults.cpp LIBS softbench::bench)
endif()

# Regression: T1.2 seed 3 rope slip, default vs 1 correspondence round.
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo)
  softbench_add_test(test_rope_slip SOURCES test_rope_slip.cpp LIBS softbench::bench)
  target_compile_definitions(test_rope_slip PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
endif()

# Regression: T3.2's large roll needs its intermediate planner target
# (ci settings converge; planner off at full length stalls: the negative control).
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo)
  softbench_add_test(test_large_rotation SOURCES test_large_rotation.cpp LIBS softbench::bench)
  target_compile_definitions(test_large_rotation PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
endif()

# The stall rule at the paper's gain: not during the ramp (T2.1, k_p 0.1), and a negative control.
if(TARGET softbench::sim AND TARGET softbench::render AND TARGET softbench::tracking AND TARGET softbench::servo)
  softbench_add_test(test_stall_rule SOURCES test_stall_rule.cpp LIBS softbench::bench)
  target_compile_definitions(test_stall_rule PRIVATE SOFTBENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
endif()

# A strict command line: bad option values are usage errors naming option and value (exit 2),
# --version prints the build's sha, `list` lists every kind of shipped file.
add_test(NAME bench_cli_strict
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_strict
                 -DBUILD_INFO=${CMAKE_BINARY_DIR}/generated/build_info.h -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_strict.cmake)
set_tests_properties(bench_cli_strict PROPERTIES LABELS quick)

# `softbench run` for a user: progress per phase, refusal / --force of an earlier run's folder,
# SIGINT -> status interrupted with the partial files; meta.json's build sha.
add_test(NAME bench_run_ux
         COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/run_ux
                 -DBUILD_INFO=${CMAKE_BINARY_DIR}/generated/build_info.h -P ${CMAKE_CURRENT_SOURCE_DIR}/run_ux.cmake)
set_tests_properties(bench_run_ux PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

# rmse.png explains itself: episode title (never the temp folder), threshold, phases, first
# crossing and sustained convergence marked; old summaries and nulls still plot (no simulation).
add_test(NAME bench_plot_episode
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_episode_check.py ${PROJECT_SOURCE_DIR}/scripts
                 ${CMAKE_CURRENT_BINARY_DIR}/plot_episode)
set_tests_properties(bench_plot_episode PROPERTIES LABELS quick SKIP_RETURN_CODE 77)

# report.html of a suite and of a sweep, opened from disk in headless chromium: every image
# loads, the screenshot shows the figures (skipped with a message when chromium is missing).
add_test(NAME bench_report_browser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_check.py $<TARGET_FILE:softbench>
                 ${CMAKE_CURRENT_SOURCE_DIR}/report_suite.yaml ${CMAKE_CURRENT_BINARY_DIR}/report_browser
                 ${PROJECT_SOURCE_DIR}/assets/sweeps/smoke.yaml)
set_tests_properties(bench_report_browser PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 1200)

# Slurm for real: a private single-node Slurm (munged, slurmctld, slurmd on localhost) runs the
# shipped sweep array script (2 shards of `smoke`) and the afterok merge; the merged table equals
# an unsharded run's. Skipped only when slurm-wlm / munge are not installed; bounded waits.
add_test(NAME bench_slurm_smoke
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-smoke.sh $<TARGET_FILE:softbench>
                 ${CMAKE_CURRENT_BINARY_DIR}/slurm_smoke)
set_tests_properties(bench_slurm_smoke PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 1100
                     ENVIRONMENT "SLURM_SMOKE_TIMEOUT=900")
