# experiments: wires the simulator (models) and the learners (learning) together, and holds
# the command-line program.
add_library(macdec_experiments
  statistics.cpp
  estimator_audit.cpp
  progress.cpp
  episode_runner.cpp
  data_collection.cpp
  learn_request.cpp
  scenario_files.cpp
  on_policy.cpp
  controller_policy.cpp
  sweep/algorithms.cpp
  sweep/grid_axes.cpp
  controller_fingerprint.cpp
  sar_episode_source.cpp
  dpomdp/dpomdp_episode_source.cpp
  sweep/sweep_config.cpp
  sweep/records.cpp
  sweep/summary.cpp
  sweep/claims.cpp
  sweep/audit_report.cpp
  sweep/figures.cpp
  sweep/data_cache.cpp
  sweep/cell_runner.cpp
  sweep/on_policy_memo.cpp
  sweep/sweep_runner.cpp
  sweep/references.cpp
  sweep/report_writers.cpp
  sweep/shared_runs.cpp
  sweep/seeds.cpp
  sweep/output_folder.cpp
  render/trace_reader.cpp
  render/svg_render.cpp
  render/html_replay.cpp
  render/html_template.cpp
  dpomdp/collect_evaluate.cpp
  dpomdp/dpomdp_sweep.cpp
)
target_include_directories(macdec_experiments PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/macdec>)
target_link_libraries(macdec_experiments
  PUBLIC macdec_models macdec_dpomdp macdec_learning macdec_engine nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)
# The installed scenarios, where a built-in scenario name is looked for (scenario_files.cpp).
target_compile_definitions(macdec_experiments PRIVATE MACDEC_SHARE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/macdec")

if(MACDEC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_package(Boost 1.74 REQUIRED COMPONENTS mpi serialization)
  target_sources(macdec_experiments PRIVATE sweep/sweep_mpi.cpp)
  target_link_libraries(macdec_experiments PUBLIC Boost::mpi Boost::serialization MPI::MPI_CXX)
  target_compile_definitions(macdec_experiments PUBLIC MACDEC_WITH_MPI=1)
endif()

add_executable(macdec
  cli/main.cpp
  cli/commands.cpp
  cli/parse_options.cpp
  cli/option_bounds.cpp
  cli/scenario_path.cpp
  cli/cmd_demo.cpp
  cli/cmd_simulate.cpp
  cli/cmd_learn.cpp
  cli/cmd_evaluate.cpp
  cli/cmd_collect.cpp
  cli/cmd_sweep.cpp
  cli/cmd_render.cpp
  dpomdp/dpomdp_commands.cpp
)
target_include_directories(macdec PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec PRIVATE macdec_models macdec_learning macdec_experiments macdec_engine Boost::program_options nlohmann_json::nlohmann_json macdec_warnings)
# The installed scenarios, where --scenario looks when a name is not found here.
target_compile_definitions(macdec PRIVATE MACDEC_SHARE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/macdec")
