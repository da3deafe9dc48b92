# Install this build into a scratch prefix, then configure, build and run the consumer
# project against it (not under the sanitizers: the consumer is built without them).
if(NOT MACDEC_SANITIZE)
  add_test(NAME consumer_project_builds_and_runs_against_the_installed_package
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                   -DREADME=${PROJECT_SOURCE_DIR}/README.md
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(consumer_project_builds_and_runs_against_the_installed_package
                       PROPERTIES LABELS consumer TIMEOUT 900)
endif()
