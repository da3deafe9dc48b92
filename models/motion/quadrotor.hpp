#pragma once
// UAV: planar quadrotor linearised about hover (Mellinger & Kumar 2012): x'' = g pitch,
// y'' = -g roll, and attitude following the commanded angles as a first-order lag
// (time constant tau). State (x, y, vx, vy, pitch, roll); commanded (pitch, roll) held between
// control events. The system is linear, so its exact flow is the matrix exponential of the
// system augmented with the (constant) command; that exponential has a closed form per axis,
// used here for any dt (guard bisection calls flow at arbitrary times) and checked against
// Eigen's general matrix exponential in the tests.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UAV motion).
#include <span>

#include "engine/continuous_system.hpp"
#include "models/motion/geometry.hpp"

namespace models::motion {

struct QuadrotorParams {
  double gravity = 9.81;
  double attitude_time_constant = 0.1;  // s
  double max_speed = 5.0;               // m/s
  double max_tilt = 0.35;               // rad (norm of (pitch, roll) commanded)
  // Cascaded PD: desired speed = min(max_speed, position_gain * d, sqrt(2 braking_accel d));
  // desired acceleration = velocity_gain (v_des - v) - tilt_damping * (current acceleration).
  double position_gain = 2.0;      // 1/s
  double braking_acceleration = 2.0;  // m/s^2 (below g * max_tilt, leaves authority to track)
  double velocity_gain = 4.0;      // 1/s
  double tilt_damping = 0.15;      // D term on velocity, via the attitude (a = g * tilt)
};

struct QuadrotorCommand {
  double pitch = 0.0;
  double roll = 0.0;
};

// State layout.
enum QuadrotorState : std::size_t { quad_x = 0, quad_y, quad_vx, quad_vy, quad_pitch, quad_roll, quad_dimension };

class NearHoverQuadrotor : public engine::ContinuousSystem {
 public:
  explicit NearHoverQuadrotor(const QuadrotorParams& params);

  void set_command(const QuadrotorCommand& command) { command_ = command; }
  const QuadrotorCommand& command() const { return command_; }
  const QuadrotorParams& params() const { return params_; }

  std::size_t dimension() const override { return quad_dimension; }
  void derivative(std::span<const double> x, std::span<double> dxdt) const override;
  bool has_exact_flow() const override { return true; }
  void flow(std::span<const double> x0, double dt, std::span<double> x) const override;

 private:
  QuadrotorParams params_;
  QuadrotorCommand command_;
  double inv_tau_;
};

// Cascaded PD waypoint controller: position error -> desired velocity (saturated at
// max_speed, slowing near the waypoint) -> desired acceleration (P on velocity error, D via
// the attitude) -> commanded tilt (a / g), saturated at max_tilt.
QuadrotorCommand waypoint_control(std::span<const double> state, const Vec2& waypoint, const QuadrotorParams& params);

}  // namespace models::motion
