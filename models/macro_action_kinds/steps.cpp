#include "models/macro_action_kinds/steps.hpp"

#include <limits>

#include "models/robot_type.hpp"
#include "models/scenario.hpp"
#include "models/victims.hpp"

namespace models {

int nearest_free_victim(MacroActionContext& c, int site) {
  const Vec2 p = c.position();
  const std::span<const Victim> all = c.victims();
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < all.size(); ++v) {
    if ((site >= 0 && all[v].site != site) || !all[v].needs_help()) continue;
    if (c.claimed_by_other(static_cast<int>(v))) continue;
    const double d = (all[v].position - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(v);
    }
  }
  return best;
}

void go_for_victim(MacroActionContext& c, int victim, int going, int picking) {
  c.state().stage = going;
  c.state().victim = victim;
  const Vec2 target = c.victims()[static_cast<std::size_t>(victim)].position;
  const double reach = c.type().traits().pickup_distance;
  if ((c.position() - target).norm() <= reach) {
    begin_pickup(c, picking);
  } else {
    c.move_to_point(target, reach);
  }
}

void begin_pickup(MacroActionContext& c, int picking) {
  const int v = c.state().victim;
  c.stop();  // it stops at its next control tick
  c.state().stage = picking;
  c.state().claimed_victim = v;
  // Others still on their way to this victim look for another one.
  c.victim_claimed(v);
  c.record(EventKind::pickup_start, v);
  c.wait(c.type().traits().pickup_duration, picking);
}

void begin_dropoff(MacroActionContext& c, int tag) {
  c.stop();
  c.record(EventKind::dropoff_start, -1, 0);
  c.wait(c.type().traits().dropoff_duration, tag);
}

void start_pickup(MacroActionContext& c, int site, const PickUpStages& stages) {
  const int v = nearest_free_victim(c, site);
  if (v < 0) {
    c.state().stage = stages.idling;
    c.stop();
    c.wait(c.scenario().primitive_step, stages.idling);
    return;
  }
  go_for_victim(c, v, stages.going, stages.picking);
}

int complete_pickup(MacroActionContext& c) {
  const int v = c.state().victim;
  c.pick_up(v);
  return v;
}

}  // namespace models
