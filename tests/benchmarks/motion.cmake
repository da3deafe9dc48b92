add_executable(bench_motion ${CMAKE_CURRENT_LIST_DIR}/bench_motion.cpp)
target_include_directories(bench_motion PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_motion PRIVATE macdec_motion macdec_warnings)
