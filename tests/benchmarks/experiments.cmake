add_executable(bench_collect bench_collect.cpp)
target_include_directories(bench_collect PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_collect PRIVATE macdec_experiments macdec_warnings)
target_compile_definitions(bench_collect PRIVATE MACDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
