# experiments: wires the simulator (models) and the learners (learning) together, and holds
# the command-line program.
add_executable(macdec
  cli/main.cpp
  cli/commands.cpp
  cli/parse_options.cpp
  cli/cmd_demo.cpp
)
target_include_directories(macdec PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec PRIVATE macdec_engine Boost::program_options nlohmann_json::nlohmann_json macdec_warnings)
