#include "models/motion/dubins_car.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace models::motion {

namespace {

// sin(x) / x, accurate near 0 (where the arc formula's v/w (sin - sin) would cancel).
double sinc(double x) {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

}  // namespace

DubinsControl clamp_control(const DubinsControl& control, const DubinsLimits& limits) {
  const double speed = std::clamp(control.speed, 0.0, limits.max_speed);
  const double w_max = limits.max_turn_rate(speed);
  return {speed, std::clamp(control.turn_rate, -w_max, w_max)};
}

void dubins_advance(const Vec2& position, double heading, const DubinsControl& control, double dt, Vec2& position_out,
                    double& heading_out) {
  // Chord of the arc: length v dt sinc(w dt / 2), along the mean heading.
  const double half = 0.5 * control.turn_rate * dt;
  const double chord = control.speed * dt * sinc(half);
  const double mid = heading + half;
  position_out = position + chord * Vec2(std::cos(mid), std::sin(mid));
  heading_out = heading + 2.0 * half;
}

void DubinsCar::derivative(std::span<const double> x, std::span<double> dxdt) const {
  dxdt[0] = control_.speed * std::cos(x[2]);
  dxdt[1] = control_.speed * std::sin(x[2]);
  dxdt[2] = control_.turn_rate;
}

void DubinsCar::flow(std::span<const double> x0, double dt, std::span<double> x) const {
  Vec2 p;
  double h;
  dubins_advance(Vec2(x0[0], x0[1]), x0[2], control_, dt, p, h);
  x[0] = p.x();
  x[1] = p.y();
  x[2] = h;
}

Vec2 DubinsCar::velocity(double heading) const {
  return control_.speed * Vec2(std::cos(heading), std::sin(heading));
}

DubinsControl track_velocity(const Vec2& /*position*/, double heading, const Vec2& desired_velocity,
                             const DubinsLimits& limits, double control_period) {
  const double desired_speed = std::min(desired_velocity.norm(), limits.max_speed);
  if (desired_speed < 1e-9) return {};
  const double error = wrap_angle(std::atan2(desired_velocity.y(), desired_velocity.x()) - heading);
  // Speed: the desired velocity's component along the heading, so the car does not run off
  // sideways; but at least a turning fraction of it while misaligned, since the turn rate is
  // bounded by speed / radius and a stopped car could never turn.
  constexpr double turning_fraction = 0.5;
  const double speed = desired_speed * std::max(std::cos(error), turning_fraction);
  // Turn rate: align within one control period if the limit allows.
  const double w_max = limits.max_turn_rate(speed);
  const double turn_rate = std::clamp(error / control_period, -w_max, w_max);
  return {speed, turn_rate};
}

}  // namespace models::motion
