#pragma once
// Dubins car: a forward-only unicycle whose turn rate is bounded by speed / minimum turning
// radius. State (x, y, heading); inputs (speed, turn rate) held between control events, so
// the exact flow is a straight segment or a circular arc.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UGV motion).
#include <span>

#include "engine/continuous_system.hpp"
#include "models/motion/geometry.hpp"

namespace models::motion {

struct DubinsLimits {
  double max_speed = 1.0;
  double min_turning_radius = 0.25;
  double max_turn_rate(double speed) const { return speed / min_turning_radius; }
};

struct DubinsControl {
  double speed = 0.0;      // >= 0 (forward only)
  double turn_rate = 0.0;  // rad/s, counter-clockwise positive
};

// The control made admissible: speed in [0, max_speed], |turn rate| <= speed / min radius.
DubinsControl clamp_control(const DubinsControl& control, const DubinsLimits& limits);

// Same path geometry at `factor` times the speed (turn rate scaled with it, so the turning
// radius and the limits are preserved). For process noise on the achievable speed.
inline DubinsControl scale_speed(const DubinsControl& control, double factor) {
  return {control.speed * factor, control.turn_rate * factor};
}

// Pose after driving `control` for dt from (position, heading): exact arc or segment,
// numerically stable as the turn rate goes to 0. Heading is not wrapped.
void dubins_advance(const Vec2& position, double heading, const DubinsControl& control, double dt, Vec2& position_out,
                    double& heading_out);

class DubinsCar : public engine::ContinuousSystem {
 public:
  DubinsCar() = default;
  explicit DubinsCar(const DubinsControl& control) : control_(control) {}

  void set_control(const DubinsControl& control) { control_ = control; }
  const DubinsControl& control() const { return control_; }

  // State layout: [x, y, heading].
  std::size_t dimension() const override { return 3; }
  void derivative(std::span<const double> x, std::span<double> dxdt) const override;
  bool has_exact_flow() const override { return true; }
  void flow(std::span<const double> x0, double dt, std::span<double> x) const override;

  // Planar velocity of the car at `heading` under its held control.
  Vec2 velocity(double heading) const;

 private:
  DubinsControl control_;
};

// Controls that track a desired planar velocity over the next control period: turn toward
// its direction (aligning within one period if the turn-rate limit allows), speed equal to the
// desired velocity's component along the heading, but never below a turning speed while the
// heading error is large (a Dubins car cannot turn on the spot). Always admissible.
DubinsControl track_velocity(const Vec2& position, double heading, const Vec2& desired_velocity,
                             const DubinsLimits& limits, double control_period);

}  // namespace models::motion
