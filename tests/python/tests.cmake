# The Python tests (pytest with Debian's interpreter, the one the module was built for), one CTest
# test per file, on the package in build/python.
if(MACDEC_PYTHON)
  file(GLOB macdec_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_*.py)
  foreach(test_file ${macdec_python_tests})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python_${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${test_name} PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MACDEC_BIN=$<TARGET_FILE:macdec>;MACDEC_SOURCE_DIR=${PROJECT_SOURCE_DIR};MACDEC_BUILD_DIR=${PROJECT_BINARY_DIR};MACDEC_CMAKE=${CMAKE_COMMAND};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
