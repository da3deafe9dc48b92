#include "models/robots/uav.hpp"

#include <cmath>

#include "models/robot_registry.hpp"

namespace models {

UavParams read_uav_params(const engine::JsonObject& p) {
  UavParams u;
  u.traits = read_robot_traits(p, /*ground=*/false, TraitKeys::motion_and_sensing);
  RobotTraits& t = u.traits;
  motion::QuadrotorParams& q = u.quadrotor;
  q.max_speed = t.max_speed;  // the commanded speed; t.max_speed becomes its bound below
  q.gravity = p.number("gravity", engine::Interval::positive(1e3));
  q.attitude_time_constant = p.number("attitude_time_constant", engine::Interval::positive(10.0));
  q.max_tilt = p.number("max_tilt", engine::Interval{0.0, 1.5, true, false});
  q.position_gain = p.number("position_gain", engine::Interval::positive(1e3));
  q.braking_acceleration = p.number("braking_acceleration", engine::Interval::positive(1e3));
  q.velocity_gain = p.number("velocity_gain", engine::Interval::positive(1e3));
  q.tilt_damping = p.number("tilt_damping", engine::Interval::non_negative(1e3));
  // Its speed bound for guard pruning: the commanded speed plus the overshoot the PD loop may
  // add; 1.5x is a generous envelope (the guards are only skipped when out of reach).
  t.max_speed = 1.5 * q.max_speed;
  return u;
}

namespace {

std::shared_ptr<const RobotType> make_uav_type(const std::string& name, const engine::JsonObject& p,
                                               const TypeBuildContext& context) {
  const UavParams u = read_uav_params(p);
  p.finish();
  return std::make_shared<UavType>(name, u, context);
}

const RobotTypeRegistrar registrar{"uav", &make_uav_type};

}  // namespace

UavType::UavType(const std::string& name, const UavParams& params, const TypeBuildContext& context)
    : UavType(name, "uav", params, context, observer_macro_actions(context.site_count)) {}

UavType::UavType(const std::string& name, const std::string& model, const UavParams& params,
                 const TypeBuildContext& /*context*/, std::vector<MacroAction> macro_actions)
    : RobotType(name, model, params.traits, std::move(macro_actions)), params_(params) {}

std::unique_ptr<RobotBody> UavType::make_body() const { return std::make_unique<UavBody>(*this); }

UavBody::UavBody(const UavType& type) : quad_(type.params().quadrotor) { x_.assign(motion::quad_dimension, 0.0); }

void UavBody::reset(const Pose& start) {
  std::fill(x_.begin(), x_.end(), 0.0);
  x_[motion::quad_x] = start.position.x();
  x_[motion::quad_y] = start.position.y();
  start_heading_ = start.heading;
  waypoint_ = start.position;
  hover_ = false;
  quad_.set_command({});
  pending_ = {};
  input_[0] = input_[1] = 0.0;
}

double UavBody::heading(std::span<const double> x) const {
  // A hovering quadrotor has no preferred direction; report the direction of travel when
  // moving, else its starting heading.
  const double vx = x[motion::quad_vx], vy = x[motion::quad_vy];
  if (vx * vx + vy * vy < 1e-6) return start_heading_;
  return std::atan2(vy, vx);
}

void UavBody::prepare_control(const ControlInputs&, engine::RandomStream&) {
  if (hover_) {
    waypoint_ = position();
    hover_ = false;
  }
  pending_ = motion::waypoint_control(x_, waypoint_, quad_.params());
}

void UavBody::apply_control() {
  quad_.set_command(pending_);
  input_[0] = pending_.pitch;
  input_[1] = pending_.roll;
}

}  // namespace models
