# A project outside this repository that uses the installed macdec package: it defines new
# robot types with macro-actions of their own in its own source files (rover.cpp and
# heavy.cpp, shared with the repository's tests) and runs episodes with them
# (run_consumer.cmake builds and runs it against a fresh `cmake --install`). With
# -DSNIPPET=FILE it also builds the README's run-one-episode example, extracted to FILE.
cmake_minimum_required(VERSION 3.25)
project(macdec_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(macdec 0.1 REQUIRED)
add_executable(rover_demo rover_demo.cpp rover.cpp)
target_link_libraries(rover_demo PRIVATE macdec::macdec_models)
target_compile_definitions(rover_demo PRIVATE SCENARIO_DIR="${macdec_SCENARIO_DIR}")
add_executable(heavy_demo heavy_demo.cpp heavy.cpp)
target_link_libraries(heavy_demo PRIVATE macdec::macdec_models)
target_compile_definitions(heavy_demo PRIVATE SCENARIO_DIR="${macdec_SCENARIO_DIR}")
if(SNIPPET)
  add_executable(one_episode ${SNIPPET})
  target_link_libraries(one_episode PRIVATE macdec::macdec_models)
endif()
