# Benchmarks: separate programs, never part of the test suite (timings do not belong in tests).
add_executable(bench_engine bench_engine.cpp)
target_include_directories(bench_engine PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_engine PRIVATE macdec_engine macdec_warnings)

file(GLOB module_bench_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(list ${module_bench_lists})
  include(${list})
endforeach()
