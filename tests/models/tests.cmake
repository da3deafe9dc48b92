# models: scenario loading, observations, victims, communication, simulator, policies.
macdec_add_tests(models_tests
  SOURCES models/test_observation.cpp models/test_scenario.cpp models/test_simulator.cpp
          models/test_safety.cpp models/test_communication.cpp models/test_determinism.cpp
          models/test_victims.cpp models/test_reference.cpp models/test_policies.cpp
          models/test_robot_registry.cpp models/test_macro_actions.cpp models/test_behaviour_frequencies.cpp
          models/test_capacity.cpp consumer/rover.cpp consumer/heavy.cpp
  LIBS macdec_models)
