# The repository's scripts that CI relies on, tested with the system's python3 (no package
# needed): the include-cycle check fails on a cycle and passes on this tree.
find_program(MACDEC_SCRIPT_PYTHON NAMES python3)
if(MACDEC_SCRIPT_PYTHON)
  add_test(NAME scripts_check_include_cycles
           COMMAND ${MACDEC_SCRIPT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/test_check_include_cycles.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(scripts_check_include_cycles PROPERTIES LABELS scripts ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
endif()
