cmake_policy(SET CMP0007 NEW)
# ctest: the `python` controller through the CLI, on T2.3 shortened to 1 s of servoing.
#  (a) examples/python/proportional.py runs: status is not error, steps.csv has servo rows;
#  (b) each class of tests/python/bad_controllers.py (raises, NaN twist, one twist too many,
#      blocks past timeout_s) ends with status error and a summary message naming the controller (its
#      script) and the problem.
# SOFTBENCH = the CLI, OUT = scratch folder, SOURCE_DIR = the repository (working directory).
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

# Runs one episode; sets <name>_status, <name>_message.
function(run_python name script)
  execute_process(COMMAND ${SOFTBENCH} run T2.3 --out ${OUT}/${name} --no-plots --no-figures --set stop.duration=1
                          --set controller.name=python --set controller.script=${script} ${ARGN}
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT (rc EQUAL 0 OR rc EQUAL 3))
    message(FATAL_ERROR "${name}: softbench run -> ${rc}: ${out}${err}")
  endif()
  if(NOT EXISTS ${OUT}/${name}/summary.json)
    message(FATAL_ERROR "${name}: no summary.json: ${out}${err}")
  endif()
  file(READ ${OUT}/${name}/summary.json summary)
  if(summary MATCHES "NaN|Infinity")
    message(FATAL_ERROR "${name}: summary.json holds NaN/inf")
  endif()
  string(JSON status GET "${summary}" status)
  string(JSON msg GET "${summary}" message)
  set(${name}_status "${status}" PARENT_SCOPE)
  set(${name}_message "${msg}" PARENT_SCOPE)
endfunction()

# (a) the example controller.
run_python(example examples/python/proportional.py)
if(example_status STREQUAL "error")
  message(FATAL_ERROR "proportional.py: status error: ${example_message}")
endif()
file(STRINGS ${OUT}/example/steps.csv rows)
list(GET rows 0 header)
string(REPLACE "," ";" columns "${header}")
list(FIND columns phase phase_col)
set(servo_rows 0)
foreach(row IN LISTS rows)
  string(REPLACE "," ";" cells "${row}")
  list(GET cells ${phase_col} phase)
  if(phase STREQUAL "servo")
    math(EXPR servo_rows "${servo_rows} + 1")
  endif()
endforeach()
if(servo_rows LESS 10)
  message(FATAL_ERROR "proportional.py: steps.csv has ${servo_rows} servo rows (expected ~30)")
endif()
message(STATUS "proportional.py: ${example_status}, ${servo_rows} servo rows")

# (b) the bad controllers: <class>|<problem>[|extra --set]; on the smoke sweep's coarse sheet with
# 1 s paths (they fail at their first act).
set(script tests/python/bad_controllers.py)
set(short "")
foreach(s "object.surface_samples=300" "object.resolution=[7, 5, 2]" "desired_path.segments.0.duration=1"
          "initial_path.segments.0.duration=1" "desired_path.settle=0.2" "initial_path.settle=0.2")
  list(APPEND short --set "${s}")
endforeach()
set(cases
  "Raises|act: raised ZeroDivisionError: division by zero"
  "NanTwist|act: twists: gripper 0 component 0 is not finite"
  "WrongCount|act: twists holds 3 twists for 2 grippers"
  "Sleeps|act: exceeded timeout_s = 0.3 s|controller.options.timeout_s=0.3")
foreach(case IN LISTS cases)
  string(REPLACE "|" ";" f "${case}")
  list(GET f 0 name)
  list(GET f 1 problem)
  set(extra ${short} --set controller.class=${name})
  list(LENGTH f n)
  if(n GREATER 2)
    list(GET f 2 s)
    list(APPEND extra --set ${s})
  endif()
  run_python(${name} ${script} ${extra})
  if(NOT ${name}_status STREQUAL "error")
    message(FATAL_ERROR "${name}: status ${${name}_status}, expected error (${${name}_message})")
  endif()
  string(FIND "${${name}_message}" "${name} (${script})" at_script)
  string(FIND "${${name}_message}" "${problem}" at_problem)
  if(at_script LESS 0 OR at_problem LESS 0)
    message(FATAL_ERROR "${name}: the message should name '${name} (${script})' and '${problem}': ${${name}_message}")
  endif()
  message(STATUS "${name}: error: ${problem}")
endforeach()
