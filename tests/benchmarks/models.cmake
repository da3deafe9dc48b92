# The SAR simulator's throughput: event-driven vs fixed-step reference (bench_sim).
add_executable(bench_sim ${CMAKE_CURRENT_LIST_DIR}/bench_sim.cpp)
target_include_directories(bench_sim PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_sim PRIVATE MACDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_sim PRIVATE macdec_models macdec_warnings)
