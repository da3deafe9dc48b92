#include "models/robot_traits.hpp"

namespace models {

RobotTraits read_robot_traits(const engine::JsonObject& p, bool ground, TraitKeys keys) {
  const bool carrier = keys == TraitKeys::carrier;
  RobotTraits t;
  t.ground = ground;
  t.radius = p.number("radius", engine::Interval::positive(10.0));
  t.senses_health = p.boolean("senses_health");
  if (carrier) t.carry_capacity = static_cast<int>(p.integer("carry_capacity", 0, 100));
  t.control_period = p.number("control_period", engine::Interval::positive(10.0));
  t.max_speed = p.number("max_speed", engine::Interval::positive(1e3));
  if (!carrier) return t;
  t.pickup_distance = p.number("pickup_distance", engine::Interval::positive(10.0));
  t.pickup_duration = p.number("pickup_duration", engine::Interval::non_negative(1e3));
  t.dropoff_duration = p.number("dropoff_duration", engine::Interval::non_negative(1e3));
  if (p.has("expert_when_partly_loaded"))
    t.expert_when_partly_loaded = p.choice("expert_when_partly_loaded", {"pick_up_here", "deliver"}) == "deliver"
                                      ? PartialLoadRule::deliver
                                      : PartialLoadRule::pick_up_here;
  return t;
}

}  // namespace models
