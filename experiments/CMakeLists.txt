# experiments: wires the simulator (models) and the learners (learning) together, and holds
# the command-line program.
add_library(macdec_experiments
  json_fields.cpp
  sweep/sweep_config.cpp
  sweep/records.cpp
  sweep/summary.cpp
  sweep/figures.cpp
)
target_include_directories(macdec_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec_experiments
  PUBLIC macdec_engine nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)

add_executable(macdec
  cli/main.cpp
  cli/commands.cpp
  cli/parse_options.cpp
  cli/cmd_demo.cpp
)
target_include_directories(macdec PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec PRIVATE macdec_experiments macdec_engine Boost::program_options nlohmann_json::nlohmann_json macdec_warnings)
