# bench_learning: PoEM iteration time against K, combined vs per-sub-episode backward messages,
# E-step GFLOP/s at |Q| = 10, iSEM speed-up from 1 to 2 threads, an mcem iteration's time split
# on the SAR simulator (`bench_learning 5`: that section only).
add_executable(bench_learning ${CMAKE_CURRENT_LIST_DIR}/bench_learning.cpp)
target_include_directories(bench_learning PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_learning PRIVATE macdec_learning macdec_experiments macdec_warnings)
target_compile_definitions(bench_learning PRIVATE MACDEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench_estep_data DATASET [Q]: one E-step's thread CPU time on a collected dataset.
add_executable(bench_estep_data ${CMAKE_CURRENT_LIST_DIR}/bench_estep_data.cpp)
target_include_directories(bench_estep_data PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_estep_data PRIVATE macdec_learning macdec_warnings)
