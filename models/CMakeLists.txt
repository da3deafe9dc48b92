# models: the search-and-rescue MacDec-POMDP on the engine (world, robots, victims,
# observations, communication, macro-actions, policies).
add_subdirectory(motion)
add_subdirectory(dpomdp)

add_library(macdec_models
  scenario.cpp
  observation.cpp
  victims.cpp
  knowledge.cpp
  robot_type.cpp
  robot_traits.cpp
  robot_registry.cpp
  macro_action_kind.cpp
  macro_action_kind_registry.cpp
  policy.cpp
  event_record.cpp
  simulator.cpp
  simulator/reference_clock.cpp
  simulator/guard_tracker.cpp
  simulator/episode_outputs.cpp
  simulator/ticks.cpp
  simulator/decisions.cpp
  simulator/macro_action_state_machine.cpp
  trace.cpp
  policies/random_policy.cpp
  policies/expert_policy.cpp
  policies/behaviour_policy.cpp
  policies/builtin_policies.cpp
)
target_include_directories(macdec_models PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/macdec>)
target_link_libraries(macdec_models
  PUBLIC macdec_motion macdec_engine nlohmann_json::nlohmann_json
  PRIVATE macdec_warnings)

# Robot types: one source file each in robots/, found by the glob, so adding a type needs no
# edit anywhere else. Each registers itself with a static RobotTypeRegistrar when the library
# is loaded: macdec_models is a shared library (BUILD_SHARED_LIBS, the default), so no object
# file is dropped for being unreferenced, in this build and for installed consumers alike.
file(GLOB robot_type_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robots/*.cpp)
target_sources(macdec_models PRIVATE ${robot_type_sources})
# Macro-action kinds: the same, one source file each in macro_action_kinds/, registered with a
# static MacroActionRegistrar (and steps.cpp, the steps they share).
file(GLOB macro_action_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/macro_action_kinds/*.cpp)
target_sources(macdec_models PRIVATE ${macro_action_sources})
get_target_property(models_type macdec_models TYPE)
if(NOT models_type STREQUAL "SHARED_LIBRARY")
  message(FATAL_ERROR "macdec_models must be a shared library (BUILD_SHARED_LIBS=ON): its robot types register themselves at load time")
endif()
