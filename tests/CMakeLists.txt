# Catch2 v2 tests, one executable per module, discovered by ctest.
# Every test case is tagged; cases tagged [slow] get the ctest label "slow", all others
# "quick", so `ctest -L quick` is the fast default set and plain `ctest` runs everything.
add_library(softbench_catch_main OBJECT catch_main.cpp)
target_link_libraries(softbench_catch_main PUBLIC Catch2::Catch2)

# softbench_add_test(<name> SOURCES a.cpp b.cpp LIBS softbench::x ...)
function(softbench_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:softbench_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  softbench_target_defaults(${name})
  catch_discover_tests(${name} TEST_SPEC "~[slow]" TEST_PREFIX "${name}:"
                       PROPERTIES LABELS quick ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
  catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "${name}:"
                       PROPERTIES LABELS slow ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")
endfunction()

foreach(sub common engine/sim engine/render controller/lattice controller/tracking controller/servo controller/baselines bench python repo)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
