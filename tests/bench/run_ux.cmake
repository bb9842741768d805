# ctest: `softbench run` as a user sees it, on a shortened T2.1 (seconds per run):
#  (1) without a terminal, progress is one line per phase (not one per frame), in the order of
#      steps.csv's phases; meta.json records the sha the binary was built from; the shape
#      figures carry a title, a legend, the status and true RMSE (final.png) and fill the frame;
#  (2) a second run into the same --out is refused (exit 2, naming the folder); with --force it
#      replaces the earlier run: no earlier figure is left beside the new summary.json;
#      on a terminal (util-linux `script`) the progress is one refreshed line with the frame count;
#  (3) SIGINT during the episode: exit 130, summary.json status "interrupted", partial steps.csv.
file(REMOVE_RECURSE ${OUT})
find_program(PYTHON NAMES python3 REQUIRED)
file(STRINGS ${BUILD_INFO} sha_line REGEX "SOFTBENCH_BUILD_GIT_SHA")
string(REGEX MATCH "\"([^\"]*)\"" _ "${sha_line}")
set(build_sha "${CMAKE_MATCH_1}")
set(short --set stop.duration=1 --set object.surface_samples=300 --set sim.dt=0.016666666666666666
          --set "object.resolution=[7, 5, 2]" --set desired_path.segments.0.duration=1
          --set initial_path.segments.0.duration=1 --set desired_path.settle=0.2 --set initial_path.settle=0.2)

# (1)
execute_process(COMMAND ${SOFTBENCH} run T2.1 --out ${OUT}/a --no-plots ${short}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT (rc EQUAL 0 OR rc EQUAL 3))
  message(FATAL_ERROR "run a exited ${rc}: ${out}${err}")
endif()
file(STRINGS ${OUT}/a/steps.csv rows)
set(phases "")
foreach(r IN LISTS rows)
  if(r MATCHES "^[0-9.e+-]+,([a-z_]+),")
    list(FIND phases "${CMAKE_MATCH_1}" i)
    if(i EQUAL -1)
      list(APPEND phases "${CMAKE_MATCH_1}")
    endif()
  endif()
endforeach()
set(printed "")
string(REPLACE "\n" ";" lines "${err}")
foreach(l IN LISTS lines)
  if(l MATCHES "^  ([a-z_]+) +frames +[0-9]+-[0-9]+ +t ")
    list(APPEND printed "${CMAKE_MATCH_1}")
  elseif(l MATCHES "frame")
    message(FATAL_ERROR "non-terminal progress printed a per-frame line: '${l}'")
  endif()
endforeach()
if(NOT printed STREQUAL phases OR phases STREQUAL "")
  message(FATAL_ERROR "progress lines (${printed}) are not one per phase of steps.csv (${phases}):\n${err}")
endif()
file(READ ${OUT}/a/meta.json meta)
string(JSON sha GET "${meta}" git_sha)
string(JSON bsha GET "${meta}" build_git_sha)
if(NOT sha STREQUAL build_sha OR NOT bsha STREQUAL build_sha)
  message(FATAL_ERROR "meta.json git_sha ${sha} / build_git_sha ${bsha}: expected the build's ${build_sha}")
endif()
# The shape figures explain themselves: title, caption on final.png, legend, object filling
# the frame (pixel checks, tests/bench/figures_check.py).
execute_process(COMMAND ${PYTHON} ${CMAKE_CURRENT_LIST_DIR}/figures_check.py ${OUT}/a RESULT_VARIABLE rc OUTPUT_VARIABLE fo)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "shape figures of run a:\n${fo}")
endif()

# (2)
execute_process(COMMAND ${SOFTBENCH} run T2.1 --out ${OUT}/a --no-plots ${short}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--out ${OUT}/a: holds an earlier run .*--force")
  message(FATAL_ERROR "a second run into ${OUT}/a exited ${rc}, expected 2 with a message:\n${err}")
endif()
set(cmd "${SOFTBENCH} run T2.1 --out ${OUT}/a --force --no-plots --no-figures")
foreach(a IN LISTS short)
  string(APPEND cmd " '${a}'")
endforeach()
find_program(SCRIPT script)
if(SCRIPT)
  # A pseudo-terminal: the progress line is redrawn in place (carriage returns) with the frame count.
  execute_process(COMMAND ${SCRIPT} -qec "${cmd}" /dev/null RESULT_VARIABLE rc OUTPUT_VARIABLE tty ERROR_VARIABLE err)
  if(NOT tty MATCHES "\r  [a-z_]+ +frame +[0-9]+ +t +[0-9.]+ s +true RMSE")
    message(FATAL_ERROR "terminal progress: no refreshed frame line:\n${tty}")
  endif()
else()
  message(STATUS "util-linux script not found: terminal progress not checked")
  execute_process(COMMAND sh -c "${cmd}" RESULT_VARIABLE rc)
endif()
if(NOT (rc EQUAL 0 OR rc EQUAL 3))
  message(FATAL_ERROR "run --force exited ${rc}")
endif()
foreach(f desired.png initial.png final.png)
  if(EXISTS ${OUT}/a/${f})
    message(FATAL_ERROR "run --force --no-figures left the earlier run's ${f} beside the new summary.json")
  endif()
endforeach()
file(READ ${OUT}/a/summary.json summary)
string(JSON nfig LENGTH "${summary}" figures)
if(NOT nfig EQUAL 0)
  message(FATAL_ERROR "summary.json lists ${nfig} figures after --no-figures")
endif()

# (3) SIGINT once the first phase has ended (its progress line is out): bounded waits only.
file(WRITE ${OUT}/int.sh "
\"$@\" 2> ${OUT}/int.err &
pid=$!
i=0
until grep -q '^  grasp ' ${OUT}/int.err 2>/dev/null; do
  i=$((i + 1)); [ $i -gt 1500 ] && { kill -9 $pid; echo 'no grasp line after 300 s' >&2; exit 90; }
  kill -0 $pid 2>/dev/null || { echo 'run ended before the signal' >&2; exit 91; }
  sleep 0.2
done
kill -INT $pid
wait $pid
")
execute_process(COMMAND sh ${OUT}/int.sh ${SOFTBENCH} run T2.1 --out ${OUT}/int --no-plots --no-figures ${short}
                        --set stop.duration=600 --set desired_path.segments.0.duration=30
                RESULT_VARIABLE rc ERROR_VARIABLE err TIMEOUT 600)
file(READ ${OUT}/int.err ierr)
if(NOT rc EQUAL 130)
  message(FATAL_ERROR "SIGINT: exit ${rc}, expected 130 (128 + SIGINT)\n${err}${ierr}")
endif()
file(READ ${OUT}/int/summary.json summary)
string(JSON status GET "${summary}" status)
string(JSON message GET "${summary}" message)
if(NOT status STREQUAL "interrupted")
  message(FATAL_ERROR "SIGINT: summary status ${status}, expected interrupted")
endif()
file(STRINGS ${OUT}/int/steps.csv srows)
list(LENGTH srows n)
if(n LESS 3)
  message(FATAL_ERROR "SIGINT: steps.csv holds ${n} lines; the frames run before the signal must be kept")
endif()
message(STATUS "run ux ok: phases ${phases}; interrupted: ${message} (${n} steps.csv lines)")
