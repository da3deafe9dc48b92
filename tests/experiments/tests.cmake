macdec_add_tests(experiments_tests
  SOURCES experiments/test_sweep_config.cpp experiments/test_records_summary.cpp experiments/test_sweep.cpp experiments/test_collection.cpp experiments/test_render.cpp experiments/test_cli.cpp experiments/test_cli_learning.cpp experiments/test_estimator_audit.cpp experiments/test_shared_runs.cpp experiments/test_demo.cpp experiments/test_controller_collection.cpp experiments/test_learners_sar.cpp experiments/test_learner_registry.cpp experiments/test_statistics.cpp experiments/test_grid_axes.cpp
  LIBS macdec_experiments)
# The command-line tests run the real program.
target_compile_definitions(experiments_tests PRIVATE MACDEC_BINARY="$<TARGET_FILE:macdec>")
add_dependencies(experiments_tests macdec)
if(MACDEC_WITH_MPI)
  target_sources(experiments_tests PRIVATE experiments/test_sweep_mpi.cpp)
endif()
# GCC 12 gives a false maybe-uninitialized warning inside <regex> in the sanitizer build.
set_source_files_properties(experiments/test_render.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
