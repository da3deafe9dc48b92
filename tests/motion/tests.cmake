macdec_add_tests(motion_tests
  SOURCES motion/test_orca.cpp motion/test_dubins_car.cpp motion/test_path_planner.cpp
          motion/test_ugv_navigator.cpp motion/test_quadrotor.cpp
  LIBS macdec_motion)
