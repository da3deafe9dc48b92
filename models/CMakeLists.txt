# models: the search-and-rescue MacDec-POMDP on the engine (world, robots, victims,
# observations, communication, macro-actions, policies).
add_subdirectory(motion)

add_library(macdec_models STATIC
  config_reader.cpp
  scenario.cpp
  observation.cpp
  victims.cpp
  knowledge.cpp
  robot_type.cpp
  robot_registry.cpp
  policy.cpp
  simulator.cpp
  trace.cpp
  policies/random_policy.cpp
  policies/expert_policy.cpp
  policies/behaviour_policy.cpp
  policies/builtin_policies.cpp
)
target_include_directories(macdec_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec_models
  PUBLIC macdec_motion macdec_engine nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)

# Robot types: one source file each in robots/, found by the glob, so adding a type needs no
# edit anywhere else. Each registers itself with a static RobotTypeRegistrar; a static
# library would drop such an object file (nothing references it), so the objects are handed
# to every program that links macdec_models as sources of its own.
file(GLOB robot_type_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robots/*.cpp)
add_library(macdec_robot_types OBJECT ${robot_type_sources})
target_include_directories(macdec_robot_types PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(macdec_robot_types PUBLIC macdec_motion macdec_engine nlohmann_json::nlohmann_json
                      PRIVATE macdec_warnings)
target_sources(macdec_models INTERFACE $<TARGET_OBJECTS:macdec_robot_types>)
