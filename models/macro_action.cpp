#include "models/macro_action.hpp"

#include <limits>

#include "models/robot_type.hpp"
#include "models/victims.hpp"

namespace models {

std::string MacroActionKind::label(int parameter) const {
  if (parameter_name_.empty()) return id_;
  return id_ + "(" + parameter_name_ + "=" + std::to_string(parameter) + ")";
}

int MacroActionContext::nearest_free_victim(int site) {
  const Vec2 p = position();
  const std::span<const Victim> all = victims();
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < all.size(); ++v) {
    if ((site >= 0 && all[v].site != site) || !all[v].needs_help()) continue;
    if (claimed_by_other(static_cast<int>(v))) continue;
    const double d = (all[v].position - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(v);
    }
  }
  return best;
}

void MacroActionContext::go_for_victim(int victim, int going, int picking) {
  state().stage = going;
  state().victim = victim;
  const Vec2 target = victims()[static_cast<std::size_t>(victim)].position;
  const double reach = type().traits().pickup_distance;
  if ((position() - target).norm() <= reach) {
    begin_pickup(picking);
  } else {
    move_to_point(target, reach);
  }
}

void MacroActionContext::begin_pickup(int picking) {
  const int v = state().victim;
  stop();  // it stops at its next control tick
  state().stage = picking;
  state().claimed_victim = v;
  // Others still on their way to this victim look for another one.
  victim_claimed(v);
  record(EventKind::pickup_start, v);
  wait(type().traits().pickup_duration, picking);
}

void MacroActionContext::begin_dropoff(int tag) {
  stop();
  record(EventKind::dropoff_start, -1, 0);
  wait(type().traits().dropoff_duration, tag);
}

}  // namespace models
