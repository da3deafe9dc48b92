# models/motion: low-level robot motion (ORCA collision avoidance, Dubins car, near-hover
# quadrotor, path planning). Domain-free geometry and control, used by the SAR robot types.
add_library(macdec_motion INTERFACE)
target_link_libraries(macdec_motion INTERFACE macdec_engine)
