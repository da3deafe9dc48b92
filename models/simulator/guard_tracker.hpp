#pragma once
// Guard tracking for one robot: its continuous state between control ticks and the guard of
// its current motion goal (inside a site, or within a radius of a point).
//
// Inputs change only at control ticks, so the state at any time is one exact flow from the
// state at the last tick (the anchor), whatever events split the interval; states are brought
// to the current time lazily, when something needs them. locate() looks for the goal's
// crossing: by the engine's bracketed bisection in the event-driven run, by sampling the
// reference clock's grid in the fixed-step reference. Internal to the simulator.
// What it implements is defined in docs/sar-domain.md ("Robots and motion", the code paragraph).
#include <cstdint>
#include <utility>
#include <span>
#include <vector>

#include "engine/continuous_system.hpp"
#include "models/robot_type.hpp"
#include "models/scenario.hpp"
#include "models/simulator/reference_clock.hpp"

namespace models::sim {

// What ends a robot's motion.
struct MotionGoal {
  enum class Kind : std::uint8_t { none, site, point };
  Kind kind = Kind::none;
  int site = -1;                 // Kind::site: inside this site
  Vec2 point = Vec2::Zero();     // Kind::point: within `radius` of it
  double radius = 0.0;
};

// The robot's dynamics seen from its anchor: engine::integrate hands flow() the state at its
// start time t0; this adapter ignores it and flows from the anchor over (t0 - anchor time) +
// dt instead, so the trajectory does not depend on where the intervals were cut.
class AnchoredSystem final : public engine::ContinuousSystem {
 public:
  const engine::ContinuousSystem* inner = nullptr;
  const std::vector<double>* anchor = nullptr;
  double offset = 0.0;  // interval start - anchor time
  std::size_t dimension() const override { return inner->dimension(); }
  void derivative(std::span<const double> x, std::span<double> dxdt) const override { inner->derivative(x, dxdt); }
  bool has_exact_flow() const override { return true; }
  void flow(std::span<const double>, double dt, std::span<double> x) const override {
    inner->flow(*anchor, offset + dt, x);
  }
};

class GuardTracker {
 public:
  // Once per simulator: the body it tracks (must outlive it and not move), the sites, the
  // type's speed bound (to skip guards out of reach) and the scenario's guard settings.
  void init(RobotBody& body, const Scenario& scenario, double max_speed);
  // At the start of an episode, after the body's reset: anchored at its state at time 0.
  void reset();

  // State at time t: one exact flow from the anchor.
  void state_at(double t, std::span<double> x) const {
    body_->system().flow(anchor_, t - anchor_time_, x);
  }
  // The body with its state brought to `now`.
  RobotBody& current(double now) {
    if (state_time_ != now) {
      state_at(now, body_->state());
      state_time_ = now;
    }
    return *body_;
  }
  // The exact state at `now`, even where a crossing left the state at the end of its
  // bisection bracket (control ticks start from it).
  void sync(double now) {
    state_at(now, body_->state());
    state_time_ = now;
  }
  // After a control tick applied new inputs: the state now is the new anchor.
  void anchor_at(double now) {
    std::copy(body_->state().begin(), body_->state().end(), anchor_.begin());
    anchor_time_ = now;
  }

  // Looks for the crossing of `goal`'s guard in (t0, t_end], t0 being now; skipped when the
  // goal cannot be reached in time. The result stays pending until commit(). (Inline up to
  // the search itself: it runs for every robot before every event.)
  void locate(const MotionGoal& goal, double t0, double t_end, const ReferenceClock& clock) {
    hit_ = false;
    if (goal.kind == MotionGoal::Kind::none) return;
    // Reach from the anchor (no flow needed): it cannot get farther than max_speed * time.
    const double dt = t_end - t0;
    const Vec2 p = body_->position(anchor_);
    const double reach = max_speed_ * (t0 + dt - anchor_time_) + 1e-9;
    const double distance = goal.kind == MotionGoal::Kind::point
                                ? (p - goal.point).norm() - goal.radius
                                : scenario_->sites[static_cast<std::size_t>(goal.site)].rect.distance(p);
    if (distance > reach) return;
    search(goal, t0, t_end, clock);
  }
  // No goal in this interval.
  void drop() { hit_ = false; }
  bool hit() const { return hit_; }
  double hit_time() const { return hit_time_; }
  // Time moved to t: a crossing at t takes the crossing state (where the guard's sign has
  // changed: the end of the bisection bracket) and stays hit(); any other is dropped.
  void commit(double t) {
    if (hit_ && hit_time_ == t) {
      std::swap(body_->state(), trial_);
      state_time_ = t;
      return;
    }
    hit_ = false;
  }
  // The goal whose guard crossed (valid while hit()).
  const MotionGoal& hit_goal() const { return goal_; }

 private:
  void search(const MotionGoal& goal, double t0, double t_end, const ReferenceClock& clock);
  void sample(double t0, double t1, const ReferenceClock& clock);

  RobotBody* body_ = nullptr;
  const Scenario* scenario_ = nullptr;
  double max_speed_ = 1.0;
  MotionGoal goal_;                                // the goal of the last locate()
  std::vector<engine::GuardFunction> site_guards_;  // built once, one per site
  engine::GuardFunction point_guard_;              // reads goal_
  std::vector<engine::GuardFunction> active_;      // the guards of this interval (0 or 1)
  engine::IntegrationOptions integration_;
  engine::IntegrationWorkspace workspace_;         // integrate()'s scratch, reused
  std::vector<double> anchor_;                     // state at the last control tick
  double anchor_time_ = 0.0;
  double state_time_ = 0.0;  // the body's state is the state at this time
  AnchoredSystem anchored_;
  std::vector<double> trial_, prev_guard_;
  bool hit_ = false;
  double hit_time_ = 0.0;
};

}  // namespace models::sim
