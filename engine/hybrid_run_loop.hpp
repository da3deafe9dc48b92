#pragma once
// The run loop of a hybrid system: discrete events on an EventQueue, and continuous dynamics
// between them whose guard crossings are events found from the state. The loop alternates
// "advance the dynamics towards the next scheduled event, stopping at the first guard crossing
// before it" with "pop and run the next event":
//
//   while not finished:
//     t_next = time of the next scheduled event        (stop when nothing is scheduled)
//     if t_next > now:
//       c = locate(now, t_next)                        (the first crossing in (now, t_next])
//       the queue's clock moves to c.time; advance(c.time, c.found)
//       if c.found: look again                          (the handler may have scheduled events)
//     pop the next event; the clock moves to its time; run it
//
// So a crossing at the very instant of a scheduled event is handled before that event, and
// events at one instant run in the queue's (time, priority, insertion) order. The loop knows
// nothing of what the state is: the system integrates it (e.g. with engine::integrate) and
// handles its crossings, and both kinds of handler may schedule or cancel events, or finish.
// What it implements is defined in docs/sar-domain.md ("Robots and motion", the code paragraph).
#include "engine/event_queue.hpp"

namespace engine {

struct GuardCrossing {
  SimTime time = 0.0;  // the first crossing, or t_end when there is none
  bool found = false;  // whether a guard crossed (possibly at t_end itself)
};

class HybridSystem {
 public:
  virtual ~HybridSystem() = default;
  // The first guard crossing in (t0, t_end], t0 being the current time; the state at t0 is
  // current. May prepare the states at the crossing, but the system's time is still t0.
  virtual GuardCrossing locate(SimTime t0, SimTime t_end) = 0;
  // Time has moved to t (the queue's now() is t): make the state current there and, when
  // `crossing`, handle the crossings at t (locate's result).
  virtual void advance(SimTime t, bool crossing) = 0;
  // Checked before every step; true stops the loop.
  virtual bool finished() const = 0;
};

struct HybridRunStats {
  long long events = 0;     // events popped and run
  long long crossings = 0;  // advance() calls with a crossing
};

// Runs until system.finished() or no event is left to run. The time reached is queue.now().
HybridRunStats run_hybrid(EventQueue& queue, HybridSystem& system);

}  // namespace engine
