# models: the search-and-rescue MacDec-POMDP on the engine (world, robots, victims,
# observations, communication, macro-actions, policies).
add_subdirectory(motion)
add_library(macdec_models INTERFACE)
target_link_libraries(macdec_models INTERFACE macdec_motion macdec_engine)
