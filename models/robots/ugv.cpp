#include "models/robots/ugv.hpp"

#include "models/robot_registry.hpp"

namespace models {

UgvParams read_ugv_params(const engine::JsonObject& p) {
  UgvParams u;
  u.traits = read_robot_traits(p, /*ground=*/true, TraitKeys::carrier);
  const RobotTraits& t = u.traits;
  u.speed_noise = p.number("speed_noise", engine::Interval{0.0, 1.0, false, true});

  motion::UgvNavigatorParams& n = u.navigator;
  n.radius = t.radius;
  n.limits.max_speed = t.max_speed;
  n.limits.min_turning_radius = p.number("min_turning_radius", engine::Interval::positive(1e3));
  {
    const engine::JsonObject o = p.object("orca");
    n.orca.neighbor_distance = o.number("neighbor_distance", engine::Interval::positive(1e3));
    n.orca.time_horizon = o.number("time_horizon", engine::Interval::positive(1e3));
    n.orca.obstacle_time_horizon = o.number("obstacle_time_horizon", engine::Interval::positive(1e3));
    n.orca_margin = o.number("margin", engine::Interval::non_negative(10.0));
    o.finish();
  }
  {
    const engine::JsonObject o = p.object("navigation");
    n.goal_tolerance = o.number("goal_tolerance", engine::Interval::positive(10.0));
    n.slow_down_distance = o.number("slow_down_distance", engine::Interval::positive(100.0));
    n.waypoint_tolerance = o.number("waypoint_tolerance", engine::Interval::positive(10.0));
    n.stall_speed = o.number("stall_speed", engine::Interval::non_negative(1e3));
    n.stall_ratio = o.number("stall_ratio", engine::Interval::closed(0.0, 1.0));
    n.stall_time = o.number("stall_time", engine::Interval::positive(1e3));
    n.stall_distance = o.number("stall_distance", engine::Interval::non_negative(1e3));
    n.escape_time = o.number("escape_time", engine::Interval::positive(1e3));
    n.escape_min_angle = o.number("escape_min_angle", engine::Interval::closed(0.0, 3.2));
    n.escape_max_angle = o.number("escape_max_angle", engine::Interval::closed(n.escape_min_angle, 3.2));
    n.safety_margin = o.number("safety_margin", engine::Interval::non_negative(10.0));
    o.finish();
  }
  {
    const engine::JsonObject o = p.object("planner");
    u.planner_clearance = o.number("clearance", engine::Interval::closed(t.radius, 10.0));
    u.planner_resolution = o.number("resolution", engine::Interval::positive(10.0));
    o.finish();
  }
  return u;
}

namespace {

std::shared_ptr<const RobotType> make_ugv_type(const std::string& name, const engine::JsonObject& p,
                                               const TypeBuildContext& context) {
  const UgvParams u = read_ugv_params(p);
  p.finish();
  return std::make_shared<UgvType>(name, u, context);
}

const RobotTypeRegistrar registrar{"ugv", &make_ugv_type};

}  // namespace

UgvType::UgvType(const std::string& name, const UgvParams& params, const TypeBuildContext& context)
    : UgvType(name, "ugv", params, context,
              params.traits.carry_capacity > 0 ? carrier_macro_actions(context.site_count)
                                               : observer_macro_actions(context.site_count)) {}

UgvType::UgvType(const std::string& name, const std::string& model, const UgvParams& params,
                 const TypeBuildContext& context, std::vector<MacroAction> macro_actions)
    : RobotType(name, model, params.traits, std::move(macro_actions)), params_(params) {
  if (!context.walls.empty())
    planner_.emplace(context.world, context.walls, params.planner_clearance, params.planner_resolution);
}

bool UgvType::reachable(const Vec2& from, const Vec2& to) const {
  return planner_ ? planner_->reachable(from, to) : true;
}

std::unique_ptr<RobotBody> UgvType::make_body() const { return std::make_unique<UgvBody>(*this); }

UgvBody::UgvBody(const UgvType& type) : type_(&type), navigator_(type.params().navigator, type.planner()) {
  x_.assign(3, 0.0);
}

void UgvBody::reset(const Pose& start) {
  x_ = {start.position.x(), start.position.y(), start.heading};
  navigator_.clear_goal();
  car_.set_control({});
  pending_ = {};
  input_[0] = input_[1] = 0.0;
}

void UgvBody::prepare_control(const ControlInputs& in, engine::RandomStream& stream) {
  // The factor is drawn every tick, so the stream's use does not depend on what the robot does.
  const double noise = type_->params().speed_noise;
  const double factor = noise > 0.0 ? stream.uniform(1.0 - noise, 1.0) : 1.0;
  if (!navigator_.has_goal()) {
    pending_ = {};
    return;
  }
  pending_ = navigator_.control(position(), heading(), velocity(), in.neighbors, in.walls, in.period, stream, factor);
}

void UgvBody::apply_control() {
  car_.set_control(pending_);
  input_[0] = pending_.speed;
  input_[1] = pending_.turn_rate;
}

}  // namespace models
