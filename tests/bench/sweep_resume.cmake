cmake_policy(SET CMP0007 NEW)
# ctest (issue 8): a sweep killed with kill -9 after its first cell finished keeps exactly the
# finished cells (plus temp folders); a rerun without --resume is refused; --resume completes
# it, removes the temp folders, and the table equals an uninterrupted run's (timings aside).
# Then SIGTERM: exit 143, the table holds the finished cells, no temp folder is left.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/sweep_common.cmake)
function(count_cells dir finished temps)
  file(GLOB done LIST_DIRECTORIES false ${dir}/*/summary.json)
  set(n 0)
  foreach(f IN LISTS done)
    if(NOT f MATCHES "\\.tmp-")
      math(EXPR n "${n} + 1")
    endif()
  endforeach()
  file(GLOB tmp LIST_DIRECTORIES true ${dir}/*.tmp-*)
  list(LENGTH tmp t)
  set(${finished} ${n} PARENT_SCOPE)
  set(${temps} ${t} PARENT_SCOPE)
endfunction()
# Starts the sweep in the background, waits until a cell folder holds summary.json, sends SIG.
function(interrupt sig dir extra rc_var)
  execute_process(COMMAND sh -c "\"${SOFTBENCH}\" sweep \"${SWEEP}\" --out \"${dir}\" --jobs 1 --no-plots ${extra} 2>\"${dir}.log\" &
pid=$!
i=0
while [ $i -lt 1200 ]; do
  for f in \"${dir}\"/*/summary.json; do
    case \"$f\" in *.tmp-*|*'*'*) ;; *) kill -${sig} $pid; wait $pid; echo $?; exit 0;; esac
  done
  i=$((i+1)); sleep 0.1
done
kill -9 $pid; echo timeout"
                  OUTPUT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(${rc_var} "${rc}" PARENT_SCOPE)
endfunction()

execute_process(COMMAND ${SOFTBENCH} sweep ${SWEEP} --out ${OUT}/ref --jobs 2 --no-plots RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "reference sweep -> ${rc}: ${err}")
endif()
untimed(${OUT}/ref/sweep.csv ref)

# kill -9 after the first finished cell.
interrupt(9 ${OUT}/run "" rc)
if(NOT rc EQUAL 137)
  message(FATAL_ERROR "kill -9: expected exit 137, got '${rc}'")
endif()
execute_process(COMMAND sleep 1)  # the children die with the parent (PR_SET_PDEATHSIG)
count_cells(${OUT}/run finished temps)
message(STATUS "after kill -9: ${finished} finished cells, ${temps} temp folders")
file(STRINGS ${OUT}/ref/sweep.csv ref_lines)
list(LENGTH ref_lines n_ref)
math(EXPR total "${n_ref} - 1")
if(finished LESS 1 OR NOT finished LESS total)
  message(FATAL_ERROR "after kill -9: ${finished} of ${total} cells finished")
endif()
execute_process(COMMAND ${SOFTBENCH} sweep ${SWEEP} --out ${OUT}/run --jobs 1 --no-plots RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--resume")
  message(FATAL_ERROR "rerun without --resume into a folder with cells: expected exit 2, got ${rc}: ${err}")
endif()
execute_process(COMMAND ${SOFTBENCH} sweep ${SWEEP} --out ${OUT}/run --jobs 2 --resume --no-plots
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "resume: ${finished} finished")
  message(FATAL_ERROR "resume -> ${rc}: ${err}")
endif()
count_cells(${OUT}/run finished temps)
untimed(${OUT}/run/sweep.csv resumed)
if(NOT temps EQUAL 0 OR NOT finished EQUAL total)
  message(FATAL_ERROR "after resume: ${finished} of ${total} cells, ${temps} temp folders")
endif()
if(NOT resumed STREQUAL ref)
  message(FATAL_ERROR "resumed sweep.csv differs from the uninterrupted run (timings aside):\n${resumed}\n---\n${ref}")
endif()

# SIGTERM: stop launching, kill the cell in flight, write the table of the finished ones.
interrupt(TERM ${OUT}/term "" rc)
if(NOT rc EQUAL 143)
  message(FATAL_ERROR "SIGTERM: expected exit 143, got '${rc}'")
endif()
count_cells(${OUT}/term finished temps)
file(STRINGS ${OUT}/term/sweep.csv term_lines)
list(LENGTH term_lines n_term)
math(EXPR rows "${n_term} - 1")
if(NOT temps EQUAL 0 OR finished LESS 1 OR NOT rows EQUAL finished)
  message(FATAL_ERROR "after SIGTERM: ${finished} finished, ${rows} table rows, ${temps} temp folders")
endif()
message(STATUS "interrupt ok: kill -9 kept the finished cells, --resume reproduced the table; SIGTERM -> 143 with ${rows} rows")
