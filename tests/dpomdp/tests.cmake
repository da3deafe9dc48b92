# dpomdp: the .dpomdp parser, the simulator, exact evaluation, collection and the commands.
macdec_add_tests(dpomdp_tests
  SOURCES dpomdp/test_dpomdp_parser.cpp dpomdp/test_dpomdp_eval.cpp dpomdp/test_dpomdp_cli.cpp dpomdp/test_dpomdp_optimal.cpp dpomdp/test_mcem.cpp
  LIBS macdec_experiments macdec_dpomdp)
target_compile_definitions(dpomdp_tests PRIVATE MACDEC_BINARY="$<TARGET_FILE:macdec>")
add_dependencies(dpomdp_tests macdec)
