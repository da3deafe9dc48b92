#pragma once
// The SAR simulator: one episode at a time on the engine's event queue, with the robots'
// continuous states integrated between events (exact flows) and macro-action terminations
// found as guard crossings. Discrete events at one instant run in (time, kind priority,
// insertion) order. Control is synchronous: at a control tick every ticking robot's input is
// computed from the old state, then all are applied.
//
// Sensing is sampled: a robot senses the site it is in at each of its control ticks and at
// each of its decisions (so passing through a site for less than a control period may go
// unnoticed); macro-action terminations are exact guard crossings.
//
// A Simulator holds the scenario by reference (it must outlive it) plus scratch state reused
// from episode to episode; it is not shared between threads: give each thread its own
// Simulator and each episode its own Policy. Episode k depends only on (scenario, seed, k,
// policy), never on what ran before or on the thread count.
// What it implements is defined in docs/sar-domain.md (the episode: every section; "Deciding from
// outside"; "Determinism").
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/decision_log.hpp"
#include "models/event_record.hpp"
#include "models/policy.hpp"
#include "models/scenario.hpp"
#include "models/victims.hpp"

namespace models {

struct EpisodeSummary {
  int saved = 0;
  int lost = 0;
  int alive = 0;                    // still waiting or carried at the end
  double discounted_return = 0.0;   // sum of gamma^t r
  double undiscounted_return = 0.0;
  double length = 0.0;              // s
  std::vector<int> decisions;       // per robot
  int communication_attempts = 0;   // pair exchanges tried in range
  int communication_successes = 0;
  int control_ticks = 0;
  int guard_events = 0;
};

struct EpisodeResult {
  engine::EpisodeLog log;
  EpisodeSummary summary;
  std::vector<EventRecord> events;  // filled when RunOptions::record_events
};

// One robot as an observer sees it.
struct RobotSnapshot {
  Pose pose;
  std::span<const double> input;  // the held input (type-specific meaning)
  int macro_action = -1;
  int carrying = -1;               // victim index, -1 when empty (first carried victim)
  std::span<const int> carried;    // every victim it carries, in pick-up order
  const RobotBody* body = nullptr;
};

// Read-only hooks, e.g. a trace writer or a test's safety checker.
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  virtual void begin(const Scenario&, std::uint64_t /*seed*/, std::uint64_t /*episode*/,
                     std::span<const Victim> /*victims*/) {}
  // After the states have been advanced to `time` (every event time; control_tick marks the
  // control ticks, called after the new inputs are applied).
  virtual void step(double /*time*/, bool /*control_tick*/, std::span<const RobotSnapshot> /*robots*/,
                    std::span<const Victim> /*victims*/) {}
  virtual void event(const EventRecord&) {}
  virtual void end(const EpisodeSummary&) {}
};

struct RunOptions {
  // Fixed-step reference: guards are sampled every `fixed_step` seconds (no bisection) and
  // every event time is rounded up to that grid; for validating the event-driven run.
  bool fixed_step = false;
  double step = 1e-3;
  bool record_events = false;
  EpisodeObserver* observer = nullptr;
};

namespace sim {
class RobotContext;  // internal: the simulator as a running macro-action sees it
}

class Simulator {
 public:
  explicit Simulator(const Scenario& scenario);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  const Scenario& scenario() const;
  int robot_count() const;
  // The robot's observation count: 18 s^2 for a robot that carries at most one, 9 (capacity
  // + 1) s^2 above (observation.hpp). Without a robot: the largest (18 s^2 for the paper's).
  int observation_count(int robot) const;
  int observation_count() const;
  int macro_action_count(int robot) const;  // UGV 7, UAV 6 (for s = 6)
  const std::string& type_name(int robot) const;
  int type_index(int robot) const;
  double discount() const;                  // gamma per second
  std::span<const RobotInfo> robots() const;
  // The initiation mask of `robot`'s type for an observation index (what decide() gets).
  void valid_macro_actions(int robot, int observation, std::span<bool> mask) const;

  // Runs episode `episode` of master seed `seed` with `policy` (begin_episode is called).
  EpisodeResult run(std::uint64_t seed, std::uint64_t episode, Policy& policy, const RunOptions& options = {});
  // Same, reusing `out`'s storage.
  void run(std::uint64_t seed, std::uint64_t episode, Policy& policy, const RunOptions& options, EpisodeResult& out);

  // Step by step, for an agent loop that decides from outside (the Python environment): the
  // episode of run(), stopped at each decision. start() sets up episode `episode` of `seed`
  // (no policy: nobody's begin_episode is called) and runs to the first decision; while
  // deciding(), pending() is what a policy's decide() would be given, and choose() applies a
  // choice as run() applies decide()'s, then runs to the next decision or the episode's end.
  // Simultaneous decisions come one at a time, in run()'s order (the next one's observation may
  // depend on the macro-action just started). Choosing what a policy would choose gives run()'s
  // EpisodeResult bit for bit. `out` fills as the episode runs and must outlive it.
  void start(std::uint64_t seed, std::uint64_t episode, const RunOptions& options, EpisodeResult& out);
  bool deciding() const;
  bool episode_over() const;  // start() was called and the episode has ended
  // Valid while deciding(); `valid` and `type_name` stay valid until the next choose().
  const DecisionContext& pending() const;
  // Throws std::invalid_argument (and changes nothing) when the macro-action is outside the
  // pending decision's initiation set or the probability outside (0, 1]; std::logic_error when
  // no decision is pending.
  void choose(PolicyChoice choice);
  // The current state, as an observer sees it (every robot brought to now, as the observer's
  // step does, which changes no result).
  double now() const;
  std::span<const RobotSnapshot> snapshot();
  std::span<const Victim> victims() const;

 private:
  friend class sim::RobotContext;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace models
