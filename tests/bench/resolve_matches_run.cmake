# ctest: `softbench resolve FILE` prints exactly the scenario.resolved.yaml that a run of FILE
# writes (engine defaults: size, resolution, stiffness, placement, sim.dt; controller options;
# the tracker's values), for shipped scenarios of several object kinds, with and without a
# --set. Each run is cut after its first frame by --timeout (the header is written first).
# Negative control: the resolved text of one scenario differs from another's.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(prev "")
foreach(case "T1.2" "T2.1" "T3.3" "CL1" "M1-rope-mismatch" "T2.1|servo.jacobian=sim|tracking.fit.gamma_matched=0.5")
  string(REPLACE "|" ";" parts "${case}")
  list(POP_FRONT parts name)
  set(sets ${parts})
  set(args "")
  foreach(s IN LISTS sets)
    list(APPEND args --set ${s})
  endforeach()
  string(MAKE_C_IDENTIFIER "${case}" id)
  execute_process(COMMAND ${SOFTBENCH} resolve ${ASSETS}/${name}.yaml ${args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE resolved ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "softbench resolve ${case} failed (${rc}): ${err}")
  endif()
  execute_process(COMMAND ${SOFTBENCH} run ${ASSETS}/${name}.yaml ${args} --out ${OUT}/${id} --timeout 0.001
                          --no-figures --no-plots
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT EXISTS ${OUT}/${id}/scenario.resolved.yaml)
    message(FATAL_ERROR "softbench run ${case} (${rc}) wrote no scenario.resolved.yaml: ${out}${err}")
  endif()
  file(READ ${OUT}/${id}/scenario.resolved.yaml written)
  if(NOT resolved STREQUAL written)
    file(WRITE ${OUT}/${id}.resolve.yaml "${resolved}")
    message(FATAL_ERROR "${case}: `softbench resolve` differs from the run's scenario.resolved.yaml "
                        "(diff ${OUT}/${id}.resolve.yaml ${OUT}/${id}/scenario.resolved.yaml)")
  endif()
  foreach(key "youngs_modulus: 0\n" "size: \\[0, 0, 0\\]" "dt: 0\n" "gamma_matched: ~")
    if(resolved MATCHES "${key}")
      message(FATAL_ERROR "${case}: the resolved scenario still holds an unresolved default (${key})")
    endif()
  endforeach()
  if(resolved STREQUAL prev)
    message(FATAL_ERROR "${case}: same resolved text as the previous scenario (the comparison would be vacuous)")
  endif()
  set(prev "${resolved}")
  message(STATUS "${case}: resolve = scenario.resolved.yaml (${rc})")
endforeach()
