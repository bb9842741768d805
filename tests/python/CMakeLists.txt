# The Python API (python/): PyController through an embedded interpreter, the CLI's `python`
# controller on a short episode, the bad controllers of this folder (status error naming the
# controller and the problem), and the softbench module (Env determinism, run_episode).
if(NOT TARGET softbench_python_controller)
  return()
endif()
set(env "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=0")

softbench_add_test(test_py_controller SOURCES test_py_controller.cpp LIBS softbench_python_controller)
target_compile_definitions(test_py_controller PRIVATE SOFTBENCH_TESTS_PYTHON_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(TARGET softbench_python_embed AND TARGET softbench)
  # `softbench run ... --set controller.name=python`: the example controller runs, the bad ones
  # end with status error and a message naming the controller and the problem.
  add_test(NAME python_cli_controllers
           COMMAND ${CMAKE_COMMAND} -DSOFTBENCH=$<TARGET_FILE:softbench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_controllers.cmake)
  # Five episodes (~1.5 min on 2 shared cores).
  set_tests_properties(python_cli_controllers PROPERTIES LABELS slow ENVIRONMENT "${env}")
endif()

if(TARGET softbench_python_module)
  # The module through Debian's interpreter: Env reset/step determinism (same seed twice
  # identical, another seed differs) and run_episode with a Python object and a name.
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_module.py ${CMAKE_CURRENT_BINARY_DIR}/module
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES LABELS quick
                       ENVIRONMENT "${env};PYTHONPATH=${SOFTBENCH_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
