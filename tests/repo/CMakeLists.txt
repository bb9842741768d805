# The repository explains itself: every reference points at a file in it, and the docs and
# READMEs describe the project as it is (scripts/check_references.py says what is checked).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: repo_references tests not registered")
  return()
endif()
add_test(NAME repo_references COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_references.py
                                      ${PROJECT_SOURCE_DIR})
# Negative control: planted references of every class must all be reported, valid ones not.
add_test(NAME repo_references_negative COMMAND Python3::Interpreter
                                               ${PROJECT_SOURCE_DIR}/scripts/check_references.py --self-test)
set_tests_properties(repo_references repo_references_negative PROPERTIES LABELS quick)
