# libFuzzer targets, one per input parser (docs/safety.md, "Fuzzing"). Only with MACDEC_FUZZ=ON
# (clang): the libraries are then compiled with -fsanitize=fuzzer-no-link,address,undefined (top
# level CMakeLists.txt) and each target links libFuzzer's main with -fsanitize=fuzzer.
# scripts/fuzz.sh builds the target macdec_fuzzers and runs each for a bounded time.
# ... and gnuplot: the figure scripts' escaping (no emitted line can run a command).
set(macdec_fuzz_parsers dataset controller scenario sweep_config trace records dpomdp gnuplot)
add_custom_target(macdec_fuzzers)
foreach(parser ${macdec_fuzz_parsers})
  add_executable(fuzz_${parser} fuzz_${parser}.cpp)
  target_include_directories(fuzz_${parser} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${parser} PRIVATE macdec_experiments macdec_warnings)
  target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  add_dependencies(macdec_fuzzers fuzz_${parser})
endforeach()
