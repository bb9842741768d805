# ctest: a suite passes its per-episode `timeout` to `softbench run --timeout`, so an episode
# over the cap ends itself with status "timeout" (partial steps.csv and summary kept) instead
# of being killed into an "error" cell. Negative control: the same suite gated on
# "converged" must fail (exit 1), so the first check cannot pass by accident. The episode cannot
# end on its own within the cap: 60 s of servoing toward a 0.1 mm threshold, no stall rule.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
foreach(kind timeout converged)
  file(WRITE ${OUT}/${kind}.yaml "name: timeout-${kind}
seeds: [1]
set: [\"stop.duration=60\", \"stop.threshold=0.0001\", \"stop.stall_window=1000\", \"object.surface_samples=300\", \"sim.dt=0.016666666666666666\"]
gates: {status: [${kind}], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 2
episodes:
  - {scenario: T2.1}
")
endforeach()

execute_process(COMMAND ${SOFTBENCH} suite ${OUT}/timeout.yaml --out ${OUT}/a --no-plots
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "suite (gate timeout) -> ${rc}: ${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the episode did not end with status timeout (exit ${rc})")
endif()
file(READ ${OUT}/a/T2.1/summary.json summary)
string(JSON status GET "${summary}" status)
string(JSON msg GET "${summary}" message)
if(NOT status STREQUAL "timeout" OR NOT msg MATCHES "wall-time cap" OR msg MATCHES "killed")
  message(FATAL_ERROR "status ${status}, message '${msg}': expected the episode's own timeout")
endif()
if(summary MATCHES "NaN|Infinity")
  message(FATAL_ERROR "summary.json holds NaN/inf")
endif()
file(STRINGS ${OUT}/a/T2.1/steps.csv rows)
list(LENGTH rows n)
if(n LESS 2)
  message(FATAL_ERROR "steps.csv lost its rows (${n} lines)")
endif()

execute_process(COMMAND ${SOFTBENCH} suite ${OUT}/converged.yaml --out ${OUT}/b --no-plots
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "negative control: a suite gated on converged passed (exit ${rc})")
endif()
