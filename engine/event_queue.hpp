#pragma once
// A discrete-event queue: events pop in (time, priority, insertion sequence) order, so
// simultaneous events always run in the same order, whatever the platform.
// What it implements is defined in docs/sar-domain.md ("Determinism": simultaneous events in (time,
// priority, insertion) order).
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace engine {

using SimTime = double;
using EventId = std::uint64_t;

// Lower priority values run first among events at the same time.
using EventPriority = int;

struct ScheduledEvent {
  SimTime time;
  EventPriority priority;
  EventId sequence;  // insertion order, unique; also the event's id
};

// Strict ordering of (time, priority, sequence).
inline bool runs_before(const ScheduledEvent& a, const ScheduledEvent& b) {
  if (a.time != b.time) return a.time < b.time;
  if (a.priority != b.priority) return a.priority < b.priority;
  return a.sequence < b.sequence;
}

class EventQueue {
 public:
  using Action = std::function<void()>;

  // Schedules `action` at `time` (must not be earlier than now()). Returns its id.
  EventId schedule(SimTime time, EventPriority priority, Action action);
  // Cancels a pending event; returns false if it already ran or was cancelled.
  bool cancel(EventId id);
  bool is_pending(EventId id) const;

  SimTime now() const { return now_; }
  bool empty() const { return live_count_ == 0; }
  std::size_t size() const { return live_count_; }
  // Time of the next live event, or +infinity when empty.
  SimTime next_time();

  // Pops and runs the next live event; returns false when the queue is empty.
  bool step();
  // Runs every event with time <= t_end, then advances now() to t_end.
  void run_until(SimTime t_end);
  void run_until_empty();
  // Runs events while `keep_going()` holds (checked before each event).
  void run_while(const std::function<bool()>& keep_going);
  // Advances the clock without running anything (t must not pass a pending event).
  void advance_to(SimTime t);

  // Pops the next live event without running it (for callers that run their own loop).
  bool pop(ScheduledEvent& event, Action& action);

  void clear();

 private:
  struct Entry {
    ScheduledEvent key;
    std::uint32_t slot;  // index into actions_
  };
  static bool heap_less(const Entry& a, const Entry& b) { return runs_before(b.key, a.key); }
  void drop_cancelled_top();

  std::vector<Entry> heap_;
  std::vector<Action> actions_;          // slot -> action (empty when free)
  std::vector<std::uint32_t> free_slots_;
  std::vector<std::uint8_t> state_;      // by sequence: 0 pending, 1 done/cancelled
  EventId next_sequence_ = 0;
  std::size_t live_count_ = 0;
  SimTime now_ = 0.0;
};

}  // namespace engine
