#pragma once
// The discrete events of a SAR episode that are worth recording (control and communication
// ticks themselves are not), and why a macro-action ended. The simulator fills them when
// RunOptions::record_events is set or an observer listens; traces are written from them.
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies") and
// models/trace_format.md.
#include <array>
#include <cstddef>
#include <cstdint>

namespace models {

enum class EventKind : std::uint8_t {
  decision,          // robot, macro_action, observation, probability
  macro_action_end,  // robot, macro_action, reason
  site_entry,        // robot, site: entering the target site of its macro-action (a guard crossing)
  pickup_start,      // robot, victim (within pick-up distance, stops)
  pickup,            // robot, victim (picked up)
  dropoff_start,     // robot, site = muster (inside the muster while holding, stops)
  delivery,          // robot, victim, value = +1
  critical,         // victim: its health falls below the critical level (not delivered yet)
  death,             // victim, robot = carrier or -1, value = -1
  communication,     // robot, other_robot, reason = 1 success / 0 failure (pairs in range only)
  episode_end,       // reason: 0 no victim left, 1 horizon
};

enum class EndReason : std::uint8_t {
  arrived,       // inside the target site
  picked_up,
  delivered,
  no_victim,     // PickUp: no victim needing help left at the site
  victim_died,   // GoToMuster: the carried victim died on the way
  timeout,
  episode_end,
  completed,     // a plain completion: the macro-action did what it does (e.g. a wait elapsed)
};

// The names traces give them (models/trace_format.md, events[i].kind and .reason), by value:
// the one table the simulator writes (models/trace.cpp) and the renderer reads
// (experiments/render/trace_reader.cpp).
inline constexpr std::array<const char*, 11> kEventKindNames{
    "decision", "macro_action_end", "site_entry", "pickup_start", "pickup", "dropoff_start",
    "delivery", "critical",         "death",      "communication", "episode_end"};
inline constexpr std::array<const char*, 8> kEndReasonNames{
    "arrived", "picked_up", "delivered", "no_victim", "victim_died", "timeout", "episode_end", "completed"};
static_assert(static_cast<std::size_t>(EventKind::episode_end) + 1 == kEventKindNames.size());
static_assert(static_cast<std::size_t>(EndReason::completed) + 1 == kEndReasonNames.size());

const char* event_kind_name(EventKind k);
const char* end_reason_name(EndReason r);

struct EventRecord {
  double time = 0.0;
  EventKind kind = EventKind::decision;
  int robot = -1;
  int other_robot = -1;
  int victim = -1;
  int site = -1;
  int macro_action = -1;
  int observation = -1;
  int reason = -1;
  double probability = 0.0;
  double value = 0.0;
};

}  // namespace models
