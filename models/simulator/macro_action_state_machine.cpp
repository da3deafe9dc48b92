// The macro-action state machine, the same for every kind: a decision starts the chosen
// macro-action (with its timeout), its kind's hooks run on its goal's guard crossing, on its
// waits and on other robots' claims of victims, and it ends with a record and a new decision.
// The kinds themselves are in models/macro_action_kinds/ (or a robot type's own file); what they
// may do is RobotContext, below.
#include <algorithm>

#include "models/simulator/simulator_impl.hpp"

namespace models {

using sim::kNoEvent;
using sim::MotionGoal;
using sim::Phase;

void Simulator::Impl::start_macro_action(RobotRuntime& rt, int m) {
  const MacroAction& a = rt.type->macro_actions()[static_cast<std::size_t>(m)];
  rt.ma.macro_action = m;
  rt.ma.kind = a.kind;
  rt.ma.parameter = a.parameter;
  rt.ma.state = MacroActionState{};
  rt.ma.phase = Phase::stationary;  // running; the kind sets a goal or a wait
  const int r = rt.index;
  rt.ma.timeout_event = schedule(clock.found_at(now() + scenario.macro_action_timeout), sim::kTimeout, [this, r] {
    robot(r).ma.timeout_event = kNoEvent;
    end_macro_action(robot(r), EndReason::timeout);
  });
  a.kind->start(rt.context);
  after_hook();
}

void Simulator::Impl::on_goal_reached(RobotRuntime& rt, const MotionGoal& goal) {
  // Another robot's crossing at the same instant may have changed this one's macro-action.
  if (rt.ma.phase != Phase::moving) return;
  if (goal.kind == MotionGoal::Kind::site) {
    if (recording()) {
      EventRecord e = make_record(EventKind::site_entry, rt.index);
      e.site = goal.site;
      record(e);
    }
    sense_here(rt);
  }
  rt.ma.kind->on_goal(rt.context);
  after_hook();
}

void Simulator::Impl::end_macro_action(RobotRuntime& rt, EndReason reason) {
  cancel(rt.ma.timeout_event);
  cancel(rt.ma.timer_event);
  if (recording()) {
    EventRecord e = make_record(EventKind::macro_action_end, rt.index);
    e.macro_action = rt.ma.macro_action;
    e.reason = static_cast<int>(reason);
    e.victim = rt.ma.state.victim;
    record(e);
  }
  rt.ma.phase = Phase::idle;
  rt.ma.state.victim = -1;
  rt.ma.state.claimed_victim = -1;
  rt.body->clear_goal();
  const int r = rt.index;
  schedule(now(), sim::kDecision, [this, r] { decide(r); });
}

void Simulator::Impl::victim_claimed(const RobotRuntime& by, int v) {
  for (RobotRuntime& other : robots)
    if (&other != &by && other.ma.phase != Phase::idle) other.ma.kind->on_victim_claimed(other.context, v);
}

void Simulator::Impl::victim_gone(int v) {
  for (RobotRuntime& rt : robots)
    if (rt.ma.phase != Phase::idle) rt.ma.kind->on_victim_gone(rt.context, v);
}

// ---- RobotContext ---------------------------------------------------------------------

namespace sim {

int RobotContext::robot() const { return rt->index; }
const RobotType& RobotContext::type() const { return *rt->type; }
const Scenario& RobotContext::scenario() const { return sim->scenario; }
double RobotContext::now() const { return sim->now(); }
int RobotContext::parameter() const { return rt->ma.parameter; }
const Observation& RobotContext::observation() const { return rt->ma.observation; }
Vec2 RobotContext::position() { return sim->current(*rt).position(); }
bool RobotContext::inside(int site) {
  return sim->scenario.sites[static_cast<std::size_t>(site)].rect.contains(sim->current(*rt).position());
}
bool RobotContext::moving() const { return rt->ma.phase == Phase::moving; }
std::span<const int> RobotContext::carrying() const { return rt->carrying; }
std::span<const Victim> RobotContext::victims() const { return sim->victims; }
MacroActionState& RobotContext::state() { return rt->ma.state; }

bool RobotContext::claimed_by_other(int victim) const {
  for (const RobotRuntime& other : sim->robots)
    if (&other != rt && other.ma.phase != Phase::idle && other.ma.state.claimed_victim == victim) return true;
  return false;
}

void RobotContext::move_to_site(int site) {
  rt->ma.goal = MotionGoal{MotionGoal::Kind::site, site, Vec2::Zero(), 0.0};
  rt->ma.phase = Phase::moving;
  rt->body->set_goal(sim->scenario.sites[static_cast<std::size_t>(site)].rect.center());
}

void RobotContext::move_to_point(const Vec2& point, double radius) {
  rt->ma.goal = MotionGoal{MotionGoal::Kind::point, -1, point, radius};
  rt->ma.phase = Phase::moving;
  rt->body->set_goal(point);
}

void RobotContext::stop() {
  rt->ma.phase = Phase::stationary;
  rt->body->clear_goal();
}

void RobotContext::wait(double duration, int tag) {
  sim->cancel(rt->ma.timer_event);
  Simulator::Impl* s = sim;
  RobotRuntime* r = rt;
  rt->ma.timer_event = sim->schedule(sim->clock.found_at(sim->now() + duration), kTimer, [s, r, tag] {
    r->ma.timer_event = kNoEvent;
    r->ma.kind->on_timer(r->context, tag);
    s->after_hook();
  });
}

void RobotContext::cancel_wait() { sim->cancel(rt->ma.timer_event); }

void RobotContext::pick_up(int v) {
  Victim& victim = sim->victims[static_cast<std::size_t>(v)];
  victim.status = VictimStatus::carried;
  victim.carrier = rt->index;
  rt->carrying.push_back(v);
  record(EventKind::pickup, v, -1);
}

void RobotContext::deliver_carried() {
  for (int v : rt->carrying) {
    Victim& victim = sim->victims[static_cast<std::size_t>(v)];
    victim.status = VictimStatus::delivered;
    victim.carrier = -1;
    victim.end_time = sim->now();
    sim->out->summary.saved += 1;
    sim->reward(+1.0);
    if (sim->recording()) {
      EventRecord e = sim->make_record(EventKind::delivery, rt->index);
      e.victim = v;
      e.value = 1.0;
      sim->record(e);
    }
  }
  rt->carrying.clear();
}

void RobotContext::record(EventKind kind, int victim, int site) {
  if (!sim->recording()) return;
  EventRecord e = sim->make_record(kind, rt->index);
  e.victim = victim;
  e.site = site;
  sim->record(e);
}

void RobotContext::victim_claimed(int victim) { sim->victim_claimed(*rt, victim); }
void RobotContext::victim_gone(int victim) { sim->victim_gone(victim); }
void RobotContext::end(EndReason reason) { sim->end_macro_action(*rt, reason); }

}  // namespace sim

}  // namespace models
