#include "models/motion/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace models::motion {

NearHoverQuadrotor::NearHoverQuadrotor(const QuadrotorParams& params) : params_(params) {
  if (!(params.attitude_time_constant > 0.0))
    throw std::invalid_argument("NearHoverQuadrotor: attitude time constant must be > 0");
  inv_tau_ = 1.0 / params.attitude_time_constant;
}

void NearHoverQuadrotor::derivative(std::span<const double> x, std::span<double> dxdt) const {
  const double g = params_.gravity;
  dxdt[quad_x] = x[quad_vx];
  dxdt[quad_y] = x[quad_vy];
  dxdt[quad_vx] = g * x[quad_pitch];
  dxdt[quad_vy] = -g * x[quad_roll];
  dxdt[quad_pitch] = (command_.pitch - x[quad_pitch]) * inv_tau_;
  dxdt[quad_roll] = (command_.roll - x[quad_roll]) * inv_tau_;
}

void NearHoverQuadrotor::flow(std::span<const double> x0, double dt, std::span<double> x) const {
  // Per axis the augmented system z = (p, v, angle, command), z' = M z, has
  // exp(M t) in closed form; with a = angle - command and decay E = exp(-t / tau):
  //   angle(t) = command + a E
  //   v(t)     = v + s g (command t + a tau (1 - E))
  //   p(t)     = p + v t + s g (command t^2 / 2 + a tau (t - tau (1 - E)))
  // (s = +1 for x/pitch, -1 for y/roll). expm1 keeps 1 - E accurate for small t.
  const double tau = params_.attitude_time_constant;
  const double one_minus_e = -std::expm1(-dt * inv_tau_);
  const double e = 1.0 - one_minus_e;
  const double c_v = tau * one_minus_e;        // integral of E
  const double c_p = tau * (dt - c_v);         // double integral of E
  const double half_t2 = 0.5 * dt * dt;
  auto axis = [&](std::size_t ip, std::size_t iv, std::size_t ia, double command, double sg) {
    const double a = x0[ia] - command;
    const double p = x0[ip], v = x0[iv];
    x[ip] = p + v * dt + sg * (command * half_t2 + a * c_p);
    x[iv] = v + sg * (command * dt + a * c_v);
    x[ia] = command + a * e;
  };
  axis(quad_x, quad_vx, quad_pitch, command_.pitch, params_.gravity);
  axis(quad_y, quad_vy, quad_roll, command_.roll, -params_.gravity);
}

QuadrotorCommand waypoint_control(std::span<const double> state, const Vec2& waypoint, const QuadrotorParams& params) {
  const double g = params.gravity;
  const Vec2 error = waypoint - Vec2(state[quad_x], state[quad_y]);
  const double d = error.norm();
  // Outer loop: speed toward the waypoint, linear near it and a constant-deceleration profile
  // further out, so the vehicle brakes in time at max_speed without a slow exponential tail.
  Vec2 v_des = Vec2::Zero();
  if (d > 1e-12) {
    const double speed = std::min({params.max_speed, params.position_gain * d,
                                   std::sqrt(2.0 * params.braking_acceleration * d)});
    v_des = error * (speed / d);
  }
  // Inner loop: P on velocity error, D through the current acceleration g * tilt (the
  // derivative of velocity), which damps the attitude lag.
  const Vec2 v(state[quad_vx], state[quad_vy]);
  const Vec2 a_now(g * state[quad_pitch], -g * state[quad_roll]);
  const Vec2 a_des = params.velocity_gain * (v_des - v) - params.tilt_damping * a_now;
  Vec2 tilt(a_des.x() / g, -a_des.y() / g);
  const double n = tilt.norm();
  if (n > params.max_tilt) tilt *= params.max_tilt / n;  // keep the direction when saturating
  return {tilt.x(), tilt.y()};
}

}  // namespace models::motion
