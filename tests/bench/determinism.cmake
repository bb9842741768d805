cmake_policy(SET CMP0007 NEW)
# ctest: same scenario + seed -> bit-identical results, timing fields aside
# (results/README.md: steps.csv ms_* columns, summary.json fps and wall_seconds, suite
# summary.csv fps_* columns; meta.json holds the start time and is not compared).
#  (a) `softbench run` twice with seed 1;
#  (b) a 2-cell suite (seeds 1 and 2) with --jobs 1 and with --jobs 2: each cell's steps.csv
#      and summary.json and the suite's summary.csv agree, and seed 1's cell equals (a);
#  negative control: seed 2 differs from seed 1 (else a comparison could pass vacuously,
#  e.g. if the noise ignored the seed or a file were empty).
# Episodes are the smoke sweep's shortened ones (coarse sheet, 1 s paths, 1 s of servoing).
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/sweep_common.cmake)
set(short "stop.duration=1" "object.surface_samples=300" "sim.dt=0.016666666666666666"
          "object.resolution=[7, 5, 2]" "desired_path.segments.0.duration=1"
          "initial_path.segments.0.duration=1" "desired_path.settle=0.2" "initial_path.settle=0.2")
set(timing_columns "^(ms_.*|fps_.*|wall_seconds)$")

# Untimed steps.csv and summary.json of an episode folder -> <var>_steps, <var>_summary.
function(untimed_episode dir var)
  if(NOT EXISTS ${dir}/summary.json OR NOT EXISTS ${dir}/steps.csv)
    message(FATAL_ERROR "${dir}: summary.json or steps.csv missing")
  endif()
  csv_without(${dir}/steps.csv steps "${timing_columns}")
  json_without(${dir}/summary.json summary fps wall_seconds task)
  string(JSON status GET "${summary}" status)
  if(status STREQUAL "error" OR status STREQUAL "timeout")
    message(FATAL_ERROR "${dir}: status ${status}: nothing deterministic to compare")
  endif()
  if(summary MATCHES "NaN|Infinity")
    message(FATAL_ERROR "${dir}/summary.json holds NaN/inf")
  endif()
  set(${var}_steps "${steps}" PARENT_SCOPE)
  set(${var}_summary "${summary}" PARENT_SCOPE)
endfunction()

function(expect_same what a b)
  if(NOT "${a}" STREQUAL "${b}")
    file(WRITE ${OUT}/${what}.a "${a}")
    file(WRITE ${OUT}/${what}.b "${b}")
    message(FATAL_ERROR "${what} differs (timings aside): diff ${OUT}/${what}.a ${OUT}/${what}.b")
  endif()
endfunction()

# (a) two runs, seed 1.
set(sets "")
foreach(s IN LISTS short)
  list(APPEND sets --set "${s}")
endforeach()
foreach(run a b)
  execute_process(COMMAND ${SOFTBENCH} run ${SCENARIO} --seed 1 --out ${OUT}/${run} --no-plots --no-figures ${sets}
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT (rc EQUAL 0 OR rc EQUAL 3))
    message(FATAL_ERROR "softbench run (${run}) failed: ${rc}: ${err}")
  endif()
  untimed_episode(${OUT}/${run} ${run})
endforeach()
expect_same(run_steps "${a_steps}" "${b_steps}")
expect_same(run_summary "${a_summary}" "${b_summary}")

# (b) the same episode as a 2-cell suite, --jobs 1 vs --jobs 2 (gates only record).
string(REPLACE ";" "\", \"" set_list "${short}")
file(WRITE ${OUT}/suite.yaml "name: determinism
seeds: [1, 2]
set: [\"${set_list}\"]
gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 120
episodes:
  - {scenario: ${SCENARIO}, name: cell}
")
foreach(jobs 1 2)
  execute_process(COMMAND ${SOFTBENCH} suite ${OUT}/suite.yaml --out ${OUT}/j${jobs} --jobs ${jobs} --no-plots --no-figures
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "suite --jobs ${jobs} -> ${rc}: ${err}")
  endif()
  untimed_episode(${OUT}/j${jobs}/cell-s1 j${jobs}s1)
  untimed_episode(${OUT}/j${jobs}/cell-s2 j${jobs}s2)
  csv_without(${OUT}/j${jobs}/summary.csv j${jobs}_table "${timing_columns}")
  # The suite's summary.json: meta (provenance, start time) aside, episodes untimed.
  json_without(${OUT}/j${jobs}/summary.json js meta)
  string(JSON n LENGTH "${js}" episodes)
  if(NOT n EQUAL 2)
    message(FATAL_ERROR "suite --jobs ${jobs}: summary.json holds ${n} episodes, expected 2")
  endif()
  foreach(i 0 1)
    string(JSON e GET "${js}" episodes ${i})
    string(JSON e REMOVE "${e}" fps)
    string(JSON e REMOVE "${e}" wall_seconds)
    string(JSON js SET "${js}" episodes ${i} "${e}")
  endforeach()
  set(j${jobs}_json "${js}")
endforeach()
foreach(f steps summary)
  expect_same(jobs_s1_${f} "${j1s1_${f}}" "${j2s1_${f}}")
  expect_same(jobs_s2_${f} "${j1s2_${f}}" "${j2s2_${f}}")
  expect_same(run_vs_suite_${f} "${a_${f}}" "${j1s1_${f}}")
endforeach()
expect_same(suite_summary_csv "${j1_table}" "${j2_table}")
expect_same(suite_summary_json "${j1_json}" "${j2_json}")

# Negative control: another seed gives other noise, so other rows.
if("${j1s1_steps}" STREQUAL "${j1s2_steps}")
  message(FATAL_ERROR "negative control: seeds 1 and 2 gave identical steps.csv (seed ignored?)")
endif()
string(LENGTH "${a_steps}" n)
string(REGEX MATCHALL "\n" rows "${a_steps}")
list(LENGTH rows nrows)
if(nrows LESS 10)
  message(FATAL_ERROR "steps.csv has only ${nrows} lines: too short to compare")
endif()
message(STATUS "deterministic: run x2, suite --jobs 1 vs 2 (${nrows} steps.csv lines, ${n} chars each); seed 2 differs")
