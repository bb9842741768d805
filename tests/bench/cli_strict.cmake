# ctest: a strict command line. Every bad option value is an error (exit 2) whose message names
# the option and the value; good values of the same options are accepted (negative controls);
# `--version` prints the sha the binary was built from (generated/build_info.h); `list` names
# the shipped sweeps and Jacobian studies and prints nothing but its sections.
file(REMOVE_RECURSE ${OUT})
file(STRINGS ${BUILD_INFO} sha_line REGEX "SOFTBENCH_BUILD_GIT_SHA")
string(REGEX MATCH "\"([^\"]*)\"" _ "${sha_line}")
set(build_sha "${CMAKE_MATCH_1}")

function(expect_error what pattern)
  execute_process(COMMAND ${SOFTBENCH} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "${what}: softbench ${ARGN} exited ${rc}, expected 2 (a usage error)\n${out}${err}")
  endif()
  if(NOT err MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: message does not match '${pattern}':\n${err}")
  endif()
  message(STATUS "${what}: ${err}")
endfunction()

function(expect_ok what)
  execute_process(COMMAND ${SOFTBENCH} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: softbench ${ARGN} exited ${rc}, expected 0\n${out}${err}")
  endif()
  set(ok_out "${out}" PARENT_SCOPE)
endfunction()

# `resolve` / `suite`/`sweep` fail at the option before loading anything, `run` too.
expect_error("negative seed" "--seed -5: expected an integer in \\[0, 4294967295\\]" run T2.1 --seed -5)
expect_error("seed not a number" "--seed 1x" run T2.1 --seed 1x)
expect_error("jobs 0" "--jobs 0: expected an integer in \\[1, " suite ci --jobs 0)
expect_error("jobs negative" "--jobs -3" sweep smoke --jobs -3)
expect_error("repeat 0" "--repeat 0: expected an integer in \\[1, " perf --repeat 0)
expect_error("empty key component" "servo\\.\\.gain" resolve T2.1 --set servo..gain=7)
expect_error("leading dot" "\\.servo\\.gain" run T2.1 --set .servo.gain=7)
# (CMake drops empty list items: the empty value goes through sh.)
expect_error("empty --out=" "--out" run T2.1 --out=)
execute_process(COMMAND sh -c "\"$0\" run T2.1 --out ''" ${SOFTBENCH} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--out '': expected a folder path")
  message(FATAL_ERROR "run --out '' exited ${rc}: ${err}")
endif()
execute_process(COMMAND sh -c "\"$0\" suite ci --out ''" ${SOFTBENCH} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--out ''")
  message(FATAL_ERROR "suite --out '' exited ${rc}: ${err}")
endif()
expect_error("negative timeout" "--timeout -1: expected seconds in \\[0, 1e6\\]" run T2.1 --timeout -1)
expect_error("infinite timeout" "--timeout inf" run T2.1 --timeout inf)
expect_error("unknown subcommand" "unknown subcommand 'frobnicate'.*subcommands: run, suite" frobnicate)
expect_error("typo subcommand" "did you mean 'sweep'" swep smoke)
# A value from --set that the scenario rejects is reported against --set, not the file.
expect_error("bad --set value" "^softbench: --set servo.gain=-1: servo.gain = -1: must be in \\(0, 100\\] \\(scenario .*T2.1.yaml\\)"
             resolve T2.1 --set servo.gain=-1)
# Found by the engine, not the scenario loader: named by the public key and attributed to --set.
expect_error("engine check via --set" "^softbench: --set object.resolution=\\[3, 5, 2\\]: object.resolution\\[0\\] = 3: must be >= 8"
             run T3.1 --out ${OUT}/engine --set "object.resolution=[3, 5, 2]")
# An out-of-range value must not print a type's limits (e.g. a 300-digit double).
execute_process(COMMAND ${SOFTBENCH} run T2.1 --timeout -1 ERROR_VARIABLE err OUTPUT_QUIET)
if(err MATCHES "[0-9]{30}")
  message(FATAL_ERROR "--timeout -1 printed a huge number: ${err}")
endif()

# Negative controls: the same options with good values pass the command line.
expect_ok("good --set" resolve T2.1 --set servo.gain=0.3 --set grippers[0].radius=0.02)
if(NOT ok_out MATCHES "gain: 0.3")
  message(FATAL_ERROR "resolve --set servo.gain=0.3 did not set it:\n${ok_out}")
endif()

expect_ok("--version" --version)
if(NOT ok_out MATCHES "^softbench [0-9]+\\.[0-9]+" OR NOT ok_out MATCHES "git ${build_sha}")
  message(FATAL_ERROR "--version does not print the build sha ${build_sha}:\n${ok_out}")
endif()

expect_ok("list" list)
foreach(want "Scenarios" "T2.1" "Suites" "ci " "Sweeps" "smoke" "stiffness-paper" "Jacobian studies" "grippers" "Demos"
             "Controllers" "arap" "pose-replay" "adaptive" "python")
  if(NOT ok_out MATCHES "${want}")
    message(FATAL_ERROR "softbench list lacks '${want}':\n${ok_out}")
  endif()
endforeach()
# Only section headers ("Title:"), indented entries and (controllers) their indented options.
string(REPLACE ";" "<semicolon>" text "${ok_out}")
string(REPLACE "\n" ";" lines "${text}")
foreach(l IN LISTS lines)
  if(NOT l STREQUAL "" AND NOT l MATCHES "^  [^ ]" AND NOT l MATCHES "^    [^ ]" AND NOT l MATCHES ":$")
    message(FATAL_ERROR "softbench list: stray line '${l}'")
  endif()
endforeach()
message(STATUS "strict command line ok (build ${build_sha})")
