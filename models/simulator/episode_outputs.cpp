// What an episode puts out: its event records (to the run's output and its observer), its
// rewards (into the decision log and the summary) and the observer's steps.
#include <cmath>

#include "models/simulator/simulator_impl.hpp"

namespace models {

void Simulator::Impl::record(const EventRecord& e) {
  if (options.record_events) out->events.push_back(e);
  if (options.observer) options.observer->event(e);
}

EventRecord Simulator::Impl::make_record(EventKind kind, int robot) const {
  EventRecord e;
  e.time = now();
  e.kind = kind;
  e.robot = robot;
  return e;
}

void Simulator::Impl::reward(double value) {
  out->log.rewards.push_back(engine::Reward{now(), value});
  out->summary.undiscounted_return += value;
  out->summary.discounted_return += std::pow(scenario.discount, now()) * value;
}

void Simulator::Impl::observer_step(bool control_tick) {
  update_snapshots();
  options.observer->step(now(), control_tick, snapshots, victims);
}

void Simulator::Impl::update_snapshots() {
  for (RobotRuntime& rt : robots) current(rt);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotRuntime& rt = robots[i];
    RobotSnapshot& s = snapshots[i];
    s.pose.position = rt.body->position();
    s.pose.heading = rt.body->heading();
    s.input = rt.body->held_input();
    s.macro_action = rt.ma.macro_action;
    s.carrying = rt.carrying.empty() ? -1 : rt.carrying.front();
    s.carried = rt.carrying;
    s.body = rt.body.get();
  }
}

}  // namespace models
