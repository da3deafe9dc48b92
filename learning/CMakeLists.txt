# learning: Mealy finite-state controllers, datasets of episodes, PoEM, iSEM and off-policy
# evaluation. Knows episodes, observation and macro-action counts and controllers; never robots.
add_library(macdec_learning
  controller.cpp
  controller_io.cpp
  memory_estimate.cpp
  controller_executor.cpp
  valid_sets.cpp
  dataset.cpp
  epoch_view.cpp
  learning_data.cpp
  e_step.cpp
  m_step.cpp
  reward_weights.cpp
  poem.cpp
  off_policy.cpp
  isem.cpp
  estimators.cpp
  frequency_baseline.cpp
  learner_registry.cpp
  learners/slot_learners.cpp
  learners/frequency_learner.cpp
  learners/awr_learner.cpp
  learners/mcem_learner.cpp
  learners/init_choice.cpp
  learners/row_search_learner.cpp
  episode_source.cpp
  awr.cpp
  mcem.cpp
  row_search.cpp
)
target_include_directories(macdec_learning PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/macdec>)
target_link_libraries(macdec_learning
  PUBLIC macdec_engine Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)
