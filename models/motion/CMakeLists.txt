# models/motion: low-level robot motion (ORCA collision avoidance, Dubins car, near-hover
# quadrotor, path planning). Domain-free geometry and control, used by the SAR robot types.
add_library(macdec_motion
  orca.cpp
  dubins_car.cpp
  path_planner.cpp
  ugv_navigator.cpp
  quadrotor.cpp
)
target_link_libraries(macdec_motion
  PUBLIC macdec_engine Eigen3::Eigen
  PRIVATE macdec_warnings)
