macdec_add_tests(experiments_tests
  SOURCES experiments/test_sweep_config.cpp experiments/test_records_summary.cpp
  LIBS macdec_experiments)
