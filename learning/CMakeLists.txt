# learning: Mealy finite-state controllers, PoEM, iSEM and off-policy evaluation.
# Knows episodes and controllers, never robots.
add_library(macdec_learning INTERFACE)
target_link_libraries(macdec_learning INTERFACE macdec_engine)
