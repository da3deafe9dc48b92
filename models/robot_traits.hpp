#pragma once
// The traits every robot type has (size, ground or air, what it carries and senses, control
// period, speed bound, pick-up and drop-off timings: docs/sar-domain.md, "Robots and motion" and
// "Macro-actions and initiation sets"), and the one reader of their keys in a scenario's
// robot_types entry, which the built-in types (models/robots/) and types of other projects share.
#include <cstdint>

#include "engine/json_input.hpp"

namespace models {

// What the expert policy (models/policies/expert_policy.hpp) does with a carrier that holds
// at least one victim but fewer than its capacity. The JSON field of a carrier type is
// "expert_when_partly_loaded": "pick_up_here" (the default) or "deliver". A robot that carries
// at most one is never partly loaded, so the rule does not change the paper's expert.
enum class PartialLoadRule : std::uint8_t {
  pick_up_here,  // PickUp again while at a victim site whose observed state is 1 or 2, else GoToMuster
  deliver,       // GoToMuster as soon as it holds one
};

struct RobotTraits {
  double radius = 0.3;
  bool ground = true;            // avoids other ground robots and walls, and is blocked by walls
  bool senses_health = true;     // reports 0/1/2 at a site; false: 1 when live victims are present
  int carry_capacity = 0;        // victims carried at once; 0: cannot carry. It observes how many
                                 // it carries (0 .. capacity): observation.hpp
  PartialLoadRule expert_when_partly_loaded = PartialLoadRule::pick_up_here;
  double control_period = 0.2;   // s, control ticks at multiples of it
  double max_speed = 1.0;        // bound on the planar speed (used to skip far guards)
  double pickup_distance = 0.3;  // carriers: within this of the victim to pick it up
  double pickup_duration = 1.0;  // carriers: stationary time of a pick-up
  double dropoff_duration = 1.0; // carriers: stationary time of a drop-off inside the muster
};

// Which trait keys a type's entry holds. Every type: radius, senses_health, control_period and
// max_speed. A carrier type (the UGV, also with carry_capacity 0) besides: carry_capacity,
// pickup_distance, pickup_duration, dropoff_duration and the optional expert_when_partly_loaded.
// The others cannot carry (carry_capacity 0).
enum class TraitKeys : std::uint8_t { motion_and_sensing, carrier };

// Reads those keys of a robot_types entry through the strict reader, in a fixed order (it
// decides which error is reported first), without calling p.finish(): the type reads its own
// keys from the same block, then calls it. `ground` is the type's, not a key.
RobotTraits read_robot_traits(const engine::JsonObject& p, bool ground, TraitKeys keys);

}  // namespace models
