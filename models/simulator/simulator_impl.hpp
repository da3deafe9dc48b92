#pragma once
// Inside the simulator (models/simulator.hpp): the per-episode state and the handlers of its
// events, one concern per source file:
//   models/simulator.cpp                the episode: set-up, the hybrid run loop's hooks
//                                        (guard crossings), victims' events, the episode's end
//   models/simulator/reference_clock.*   the fixed-step reference's grid
//   models/simulator/guard_tracker.*     one robot's state between ticks and its goal's guard
//   models/simulator/ticks.cpp           control ticks (synchronous inputs) and communication
//   models/simulator/decisions.cpp       observations and decisions (sensing: inline below)
//   models/simulator/macro_action_state_machine.cpp
//                                        the macro-action state machine
//   models/simulator/episode_outputs.cpp what an episode puts out: event records, rewards,
//                                        observer steps
// Internal: not part of the library's interface.
// What it implements is defined in docs/sar-domain.md (every section).
#include <limits>
#include <memory>
#include <vector>

#include "engine/event_queue.hpp"
#include "engine/hybrid_run_loop.hpp"
#include "engine/random_stream.hpp"
#include "models/knowledge.hpp"
#include "models/macro_action_kind.hpp"
#include "models/simulator.hpp"
#include "models/simulator/guard_tracker.hpp"
#include "models/simulator/reference_clock.hpp"

namespace models {

namespace sim {

// Fixed priorities of simultaneous events (lower runs first): a death settles before anything
// that may depend on it; a wait (a pick-up, a drop-off) that completes at the timeout instant
// completes; a decision at the instant of a communication or control tick is taken before
// it (so a decision whose time a fixed-step run rounds up onto a tick still sees what the
// exact run saw), and sets its goal before the control tick computes inputs.
enum Priority : engine::EventPriority {
  kDeath = 0,
  kTimer = 1,
  kTimeout = 2,
  kDecision = 3,
  kCommunication = 4,
  kControl = 5,
  kHorizon = 6,
};

inline constexpr engine::EventId kNoEvent = std::numeric_limits<engine::EventId>::max();

// Where a robot's macro-action stands: not running (deciding), moving to its goal (whose
// guard is tracked), or running without a goal (stopped, waiting).
enum class Phase : std::uint8_t { idle, moving, stationary };

struct RobotRuntime;

// The MacroActionContext of one robot: the simulator as its running macro-action sees it.
class RobotContext final : public MacroActionContext {
 public:
  Simulator::Impl* sim = nullptr;
  RobotRuntime* rt = nullptr;

  int robot() const override;
  const RobotType& type() const override;
  const Scenario& scenario() const override;
  double now() const override;
  int parameter() const override;
  const Observation& observation() const override;
  Vec2 position() override;
  bool inside(int site) override;
  bool moving() const override;
  std::span<const int> carrying() const override;
  std::span<const Victim> victims() const override;
  bool claimed_by_other(int victim) const override;
  MacroActionState& state() override;
  void move_to_site(int site) override;
  void move_to_point(const Vec2& point, double radius) override;
  void stop() override;
  void wait(double duration, int tag) override;
  void cancel_wait() override;
  void pick_up(int victim) override;
  void deliver_carried() override;
  void record(EventKind kind, int victim, int site) override;
  void victim_claimed(int victim) override;
  void victim_gone(int victim) override;
  void end(EndReason reason) override;
};

// The macro-action state machine's per-robot state.
struct MacroActionRun {
  int macro_action = -1;
  const MacroActionKind* kind = nullptr;
  int parameter = 0;
  Phase phase = Phase::idle;
  MotionGoal goal;           // while moving
  MacroActionState state;    // the kind's own
  Observation observation;   // at the decision that started it
  engine::EventId timeout_event = kNoEvent;
  engine::EventId timer_event = kNoEvent;
};

struct RobotRuntime {
  int index = 0;
  int type_index = 0;
  const RobotType* type = nullptr;
  std::unique_ptr<RobotBody> body;
  engine::RandomStream motion;
  engine::RandomStream observation;
  Knowledge knowledge;
  std::unique_ptr<bool[]> mask;  // the initiation mask of the last decision
  int last_site = 0;             // the site it was last seen in (at a tick or a decision)
  std::vector<int> carrying;
  MacroActionRun ma;
  RobotContext context;
  GuardTracker guards;
};

// Control ticks: per robot type, the period and the next tick; the ground robots' state
// snapshot every input of a tick is computed from.
struct ControlTicks {
  std::vector<double> period;  // per type
  std::vector<long long> index;
  std::vector<double> time;
  std::vector<Rect> walls;     // walls + world boundary slabs
  std::vector<int> ground_robot;
  std::vector<motion::OrcaNeighbor> ground_snapshot;
  std::vector<motion::OrcaNeighbor> neighbors;
  std::vector<bool> ticking;
};

}  // namespace sim

struct Simulator::Impl final : engine::HybridSystem {
  using RobotRuntime = sim::RobotRuntime;

  const Scenario& scenario;
  std::vector<RobotRuntime> robots;
  std::vector<RobotInfo> infos;
  std::vector<Victim> victims;
  VictimPlacementScratch placement;
  engine::EventQueue queue;
  engine::RandomStream victim_stream;
  engine::RandomStream communication_stream;
  long long communication_index = 0;
  sim::ControlTicks ticks;
  sim::ReferenceClock clock;
  std::vector<RobotSnapshot> snapshots;

  // Per run.
  Policy* policy = nullptr;
  EpisodeResult* out = nullptr;
  RunOptions options;
  bool done = false;
  // Stepping (Simulator::start): no policy; a decision stops the run loop until choose().
  bool stepping = false;
  bool paused = false;
  DecisionContext pending;

  explicit Impl(const Scenario& s);

  // The current time: the queue's clock (moved by the run loop, at events and crossings).
  double now() const { return queue.now(); }
  RobotRuntime& robot(int r) { return robots[static_cast<std::size_t>(r)]; }
  RobotBody& current(RobotRuntime& rt) { return rt.guards.current(now()); }

  // ---- the episode (simulator.cpp) ----
  void begin(std::uint64_t seed, std::uint64_t episode);
  void run_loop();
  // Runs the loop until a decision stops it (stepping) or the episode ends; then its end.
  void run_until_decision();
  void end_episode();
  bool finished() const override { return done || paused; }
  engine::GuardCrossing locate(double t0, double t_end) override;
  void advance(double t_star, bool crossing) override;
  void finish(int reason);
  void check_end();
  void become_critical(int v);
  void death(int v);

  // ---- records (simulator/episode_outputs.cpp) ----
  bool recording() const { return options.record_events || options.observer != nullptr; }
  void record(const EventRecord& e);
  EventRecord make_record(EventKind kind, int robot = -1) const;
  void reward(double value);
  // After the states have moved to now (every event time): the observer's step.
  void notify_step(bool control_tick) {
    if (options.observer) observer_step(control_tick);
  }
  void observer_step(bool control_tick);

  // ---- ticks (simulator/ticks.cpp) ----
  void control_tick();
  void communication_tick();

  // ---- sensing and decisions (simulator/decisions.cpp) ----
  // (Inline: sensing runs at every control tick of every robot.)
  int site_containing(const Vec2& p) const {
    for (std::size_t i = 0; i < scenario.sites.size(); ++i)
      if (scenario.sites[i].rect.contains(p)) return static_cast<int>(i);
    return -1;
  }
  SiteCensus census(int site) const {
    SiteCensus c;
    for (const Victim& v : victims) {
      if (v.site != site || !v.needs_help()) continue;
      ++c.needing_help;
      if (v.critical) ++c.critical;
    }
    return c;
  }
  // Own sensing of the site the robot is in (if any); returns the site or -1.
  int sense_here(RobotRuntime& rt) {
    const int site = site_containing(current(rt).position());
    if (site >= 0) {
      rt.knowledge.sense(site, rt.type->sense(census(site)), now());
      rt.last_site = site;
    }
    return site;
  }
  int noisy(RobotRuntime& rt, int state);
  void decide(int r);
  // decide()'s two halves: the observation and initiation mask (into rt), and the choice's
  // record and macro-action.
  DecisionContext observe(int r);
  void apply_choice(int r, int observation, const PolicyChoice& choice);
  void update_snapshots();

  // ---- the macro-action state machine (simulator/macro_action_state_machine.cpp) ----
  template <class F>
  engine::EventId schedule(double t, sim::Priority p, F&& f) {
    return queue.schedule(t, p, std::forward<F>(f));
  }
  void cancel(engine::EventId& id) {
    if (id != sim::kNoEvent) queue.cancel(id);
    id = sim::kNoEvent;
  }
  void start_macro_action(RobotRuntime& rt, int m);
  void on_goal_reached(RobotRuntime& rt, const sim::MotionGoal& goal);
  void end_macro_action(RobotRuntime& rt, EndReason reason);
  // The hooks of the other running macro-actions (robot order).
  void victim_claimed(const RobotRuntime& by, int v);
  void victim_gone(int v);
  // After a hook: the episode ends when it left no victim in play.
  void after_hook() { check_end(); }
};

}  // namespace models
