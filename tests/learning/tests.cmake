macdec_add_tests(learning_tests
  SOURCES learning/test_controller.cpp learning/test_epoch_view.cpp learning/test_e_step.cpp
          learning/test_poem.cpp learning/test_isem.cpp learning/test_dataset.cpp learning/test_valid_sets.cpp
          learning/test_estimators.cpp learning/test_frequency_baseline.cpp learning/test_controller_executor.cpp learning/test_awr.cpp
          learning/test_row_search.cpp
  LIBS macdec_learning)
