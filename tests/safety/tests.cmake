# Issue 10: safe outputs, no shell, bounded inputs, exact resumes, and the small things.
# The command-line cases run the real program from an argument vector (never a shell).
macdec_add_tests(safety_tests
  SOURCES safety/test_outputs.cpp safety/test_no_shell.cpp safety/test_bounds.cpp safety/test_resume.cpp
          safety/test_small.cpp safety/test_fuzz_regressions.cpp safety/test_input_errors.cpp safety/test_second_pass.cpp ${PROJECT_SOURCE_DIR}/experiments/cli/scenario_path.cpp
  LIBS macdec_experiments)
target_compile_definitions(safety_tests PRIVATE MACDEC_BINARY="$<TARGET_FILE:macdec>")
add_dependencies(safety_tests macdec)

# A deterministic mutation driver for every parser (no libFuzzer with GCC): seeded byte flips,
# truncations and splices of valid files, bounded in time and iterations. The coverage-guided
# libFuzzer targets are in tests/fuzz (scripts/fuzz.sh).
macdec_add_tests(fuzz_parsers
  SOURCES safety/fuzz_parsers.cpp
  LIBS macdec_experiments)
target_compile_definitions(fuzz_parsers PRIVATE MACDEC_BINARY="$<TARGET_FILE:macdec>")
add_dependencies(fuzz_parsers macdec)
