# engine: domain-free discrete-event simulation core (time, events, random streams,
# continuous dynamics, decision logs, thread pool; io/: the operating-system plumbing of files
# and processes). Knows nothing of robots or SAR.
add_library(macdec_engine
  event_queue.cpp
  random_stream.cpp
  continuous_system.cpp
  hybrid_run_loop.cpp
  thread_pool.cpp
  io/atomic_file.cpp
  io/output_path.cpp
  io/temp_files.cpp
  io/child_process.cpp
  io/text_file.cpp
  input_error.cpp
  json_input.cpp
  gnuplot_text.cpp
)
target_include_directories(macdec_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/macdec>)
target_link_libraries(macdec_engine
  PUBLIC Eigen3::Eigen Boost::headers Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)
