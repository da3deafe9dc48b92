#include "models/event_record.hpp"

namespace models {

const char* event_kind_name(EventKind k) {
  switch (k) {
    case EventKind::decision: return "decision";
    case EventKind::macro_action_end: return "macro_action_end";
    case EventKind::site_entry: return "site_entry";
    case EventKind::pickup_start: return "pickup_start";
    case EventKind::pickup: return "pickup";
    case EventKind::dropoff_start: return "dropoff_start";
    case EventKind::delivery: return "delivery";
    case EventKind::critical: return "critical";
    case EventKind::death: return "death";
    case EventKind::communication: return "communication";
    case EventKind::episode_end: return "episode_end";
  }
  return "?";
}

const char* end_reason_name(EndReason r) {
  switch (r) {
    case EndReason::arrived: return "arrived";
    case EndReason::picked_up: return "picked_up";
    case EndReason::delivered: return "delivered";
    case EndReason::no_victim: return "no_victim";
    case EndReason::victim_died: return "victim_died";
    case EndReason::timeout: return "timeout";
    case EndReason::episode_end: return "episode_end";
    case EndReason::completed: return "completed";
  }
  return "?";
}

}  // namespace models
