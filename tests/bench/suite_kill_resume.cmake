cmake_policy(SET CMP0007 NEW)
# ctest: a `softbench suite` (tests/bench/suite_kill.yaml, 3 short episodes) killed
# after its first finished episode, once with kill -9 and once with SIGINT, keeps exactly the
# finished episode folders and no half-written file (no `*.tmp.<pid>` file outside a temp
# folder; every kept summary.json parses); `--resume` runs only the rest, leaves no temp
# folder, and its summary.csv equals an uninterrupted run's, timing columns (fps_*) aside.
# SIGINT also writes the table of the finished episodes, marked incomplete (never "passed"), and
# exits 130; --resume with other --set values is refused naming the key; shards sharing a folder
# plus a final --resume give the same table. Negative control: the
# interrupted runs really lost episodes (finished < total), so resume had work to do.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/sweep_common.cmake)
set(timing_columns "^(fps_.*|wall_seconds)$")


# Half-written files: WriteFileAtomic's temp files (<file>.tmp.<pid>) outside cell temp folders.
function(expect_no_partial_files dir)
  file(GLOB_RECURSE partial ${dir}/*.tmp.*)
  list(FILTER partial EXCLUDE REGEX "\\.tmp-[0-9]+/")
  if(partial)
    message(FATAL_ERROR "half-written files in ${dir}: ${partial}")
  endif()
endfunction()

# Starts the suite in the background and sends SIG after its first finished episode.
function(interrupt sig dir rc_var)
  interrupt_after_first_cell("\"${SOFTBENCH}\" suite \"${SUITE}\" --out \"${dir}\" --jobs 1 --no-plots --no-figures"
                             ${sig} ${dir} rc)
  set(${rc_var} "${rc}" PARENT_SCOPE)
endfunction()

function(resume dir finished)
  execute_process(COMMAND ${SOFTBENCH} suite ${SUITE} --out ${dir} --jobs 2 --resume --no-plots --no-figures
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT err MATCHES "resume: ${finished} finished")
    message(FATAL_ERROR "resume of ${dir} -> ${rc}: ${err}")
  endif()
  count_cells(${dir} n temps)
  expect_no_partial_files(${dir})
  if(NOT temps EQUAL 0 OR NOT n EQUAL ${total})
    message(FATAL_ERROR "after resume of ${dir}: ${n} of ${total} episodes, ${temps} temp folders")
  endif()
  csv_without(${dir}/summary.csv resumed "${timing_columns}")
  if(NOT resumed STREQUAL ref)
    message(FATAL_ERROR "resumed ${dir}/summary.csv differs from the uninterrupted run (timings aside):\n${resumed}\n---\n${ref}")
  endif()
endfunction()

execute_process(COMMAND ${SOFTBENCH} suite ${SUITE} --out ${OUT}/ref --jobs 2 --no-plots --no-figures
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "reference suite -> ${rc}: ${err}")
endif()
csv_without(${OUT}/ref/summary.csv ref "${timing_columns}")
count_cells(${OUT}/ref total temps)
if(NOT total EQUAL 3 OR NOT ref MATCHES "\nsheet,arap,3,")
  message(FATAL_ERROR "reference suite: ${total} episodes, table:\n${ref}")
endif()

# kill -9: no table is written; the finished episode folders stay, plus the temp folder in flight.
interrupt(9 ${OUT}/kill rc)
if(NOT rc EQUAL 137)
  message(FATAL_ERROR "kill -9: expected exit 137, got '${rc}'")
endif()
execute_process(COMMAND sleep 1)  # the children die with the parent (PR_SET_PDEATHSIG)
count_cells(${OUT}/kill kill_finished temps)
expect_no_partial_files(${OUT}/kill)
message(STATUS "after kill -9: ${kill_finished} of ${total} episodes finished, ${temps} temp folders")
if(kill_finished LESS 1 OR NOT kill_finished LESS total)
  message(FATAL_ERROR "after kill -9: ${kill_finished} of ${total} episodes finished")
endif()
resume(${OUT}/kill ${kill_finished})

# SIGINT (Ctrl-C): the episode in flight is discarded, the table of the finished ones written.
interrupt(INT ${OUT}/int rc)
if(NOT rc EQUAL 130)
  message(FATAL_ERROR "SIGINT: expected exit 130, got '${rc}'")
endif()
count_cells(${OUT}/int int_finished temps)
expect_no_partial_files(${OUT}/int)
file(STRINGS ${OUT}/int/summary.csv lines)
list(LENGTH lines n_lines)
math(EXPR rows "${n_lines} - 1")
if(NOT temps EQUAL 0 OR int_finished LESS 1 OR NOT int_finished LESS total OR NOT rows EQUAL int_finished)
  message(FATAL_ERROR "after SIGINT: ${int_finished} finished, ${rows} table rows, ${temps} temp folders")
endif()
# An interrupted suite is never "passed": the table says how many episodes it planned and finished.
file(READ ${OUT}/int/summary.json isum)
string(JSON complete GET "${isum}" complete)
string(JSON passed GET "${isum}" gates passed)
string(JSON planned GET "${isum}" episodes_planned)
string(JSON nfin GET "${isum}" episodes_finished)
file(READ ${OUT}/int/summary.md imd)
if(complete OR passed OR NOT planned EQUAL total OR NOT nfin EQUAL int_finished OR NOT imd MATCHES "INCOMPLETE"
   OR imd MATCHES "\\*\\*passed\\*\\*")
  message(FATAL_ERROR "interrupted suite: complete ${complete}, gates.passed ${passed}, planned ${planned}, finished "
                      "${nfin} (of ${total}, ${int_finished} on disk); summary.md:\n${imd}")
endif()
resume(${OUT}/int ${int_finished})
# Negative control: the completed table is complete and passes.
file(READ ${OUT}/int/summary.json isum)
string(JSON complete GET "${isum}" complete)
string(JSON passed GET "${isum}" gates passed)
if(NOT complete OR NOT passed)
  message(FATAL_ERROR "resumed suite: complete ${complete}, gates.passed ${passed}")
endif()
# --resume with other settings than the finished episodes': refused before anything runs.
execute_process(COMMAND ${SOFTBENCH} suite ${SUITE} --out ${OUT}/int --resume --no-plots --no-figures
                        --set servo.gain=0.3 RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "was run with other settings: first differing key servo.gain \\(now 0.3")
  message(FATAL_ERROR "resume with another --set -> ${rc} (expected 2 naming servo.gain): ${err}")
endif()

# Shards into one folder (a job array): a shard's table is incomplete, exit 0; a final --resume
# runs the rest and writes the whole table, equal to the unsharded one.
execute_process(COMMAND ${SOFTBENCH} suite ${SUITE} --out ${OUT}/shard --shard 1/2 --jobs 2 --no-plots --no-figures
                RESULT_VARIABLE rc ERROR_VARIABLE err)
file(READ ${OUT}/shard/summary.json ssum)
string(JSON complete GET "${ssum}" complete)
string(JSON nfin GET "${ssum}" episodes_finished)
if(NOT rc EQUAL 0 OR complete OR NOT nfin EQUAL 2)
  message(FATAL_ERROR "suite --shard 1/2 -> ${rc}, complete ${complete}, ${nfin} finished (expected 2 of 3): ${err}")
endif()
resume(${OUT}/shard 2)
message(STATUS "suite interrupt ok: kill -9 kept ${kill_finished}, SIGINT kept ${int_finished} of ${total}; --resume reproduced the table")
