// The episode: set-up, the hybrid run loop's hooks, victims' events and the episode's end;
// the other concerns are in models/simulator/ (see simulator_impl.hpp).
#include "models/simulator.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "models/simulator/simulator_impl.hpp"

namespace models {

using sim::Phase;

Simulator::Impl::Impl(const Scenario& s) : scenario(s) {
  ticks.walls = s.walls;
  for (const Rect& r : motion::boundary_walls(s.world)) ticks.walls.push_back(r);
  robots.resize(s.robots.size());
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    RobotRuntime& rt = robots[i];
    rt.index = static_cast<int>(i);
    rt.type_index = s.robots[i].type;
    rt.type = s.types[static_cast<std::size_t>(rt.type_index)].get();
    rt.body = rt.type->make_body();
    rt.mask = std::make_unique<bool[]>(static_cast<std::size_t>(rt.type->macro_action_count()));
    rt.carrying.reserve(static_cast<std::size_t>(std::max(1, rt.type->traits().carry_capacity)));
    rt.guards.init(*rt.body, s, rt.type->traits().max_speed);
    rt.context.sim = this;
    rt.context.rt = &rt;
    if (rt.type->traits().ground) ticks.ground_robot.push_back(static_cast<int>(i));
    infos.push_back(RobotInfo{rt.type->name(), rt.type_index, rt.type->observation_count(s.site_count()),
                              rt.type->macro_action_count()});
  }
  for (const auto& t : s.types) ticks.period.push_back(t->traits().control_period);
  ticks.index.assign(ticks.period.size(), 0);
  ticks.time.assign(ticks.period.size(), 0.0);
  ticks.ground_snapshot.reserve(ticks.ground_robot.size());
  ticks.neighbors.reserve(ticks.ground_robot.size());
  ticks.ticking.assign(robots.size(), false);
  snapshots.resize(robots.size());
  clock.set_periods(s.communication.period, ticks.period);
}

void Simulator::Impl::begin(std::uint64_t seed, std::uint64_t episode) {
  queue.clear();
  done = false;
  clock.set_mode(options.fixed_step, options.step);
  out->log.decisions.clear();
  out->log.rewards.clear();
  out->events.clear();
  {
    std::vector<int> decisions = std::move(out->summary.decisions);  // keeps its storage
    out->summary = EpisodeSummary{};
    decisions.assign(robots.size(), 0);
    out->summary.decisions = std::move(decisions);
  }

  victim_stream = episode_stream(seed, episode, StreamPurpose::victims);
  communication_stream = episode_stream(seed, episode, StreamPurpose::communication);
  place_victims(scenario, victim_stream, victims, placement);

  for (RobotRuntime& rt : robots) {
    rt.body->reset(scenario.robots[static_cast<std::size_t>(rt.index)].start);
    rt.guards.reset();
    rt.motion = episode_stream(seed, episode, StreamPurpose::motion, static_cast<std::uint64_t>(rt.index));
    if (scenario.observation_noise > 0.0)  // (never drawn from without noise)
      rt.observation = episode_stream(seed, episode, StreamPurpose::observation, static_cast<std::uint64_t>(rt.index));
    rt.knowledge.reset(scenario.site_count());
    rt.ma = sim::MacroActionRun{};
    rt.last_site = std::max(0, site_containing(rt.body->position()));
    rt.carrying.clear();
  }

  if (policy) policy->begin_episode(EpisodeInfo{seed, episode, infos});
  if (options.observer) options.observer->begin(scenario, seed, episode, victims);

  for (std::size_t v = 0; v < victims.size(); ++v) {
    const int id = static_cast<int>(v);
    schedule(clock.found_at(victims[v].death_time()), sim::kDeath, [this, id] { death(id); });
    schedule(clock.found_at(victims[v].critical_time(scenario.victims.critical_health)), sim::kDeath,
             [this, id] { become_critical(id); });
  }
  for (RobotRuntime& rt : robots) {
    const int r = rt.index;
    schedule(0.0, sim::kDecision, [this, r] { decide(r); });
  }
  for (std::size_t t = 0; t < ticks.period.size(); ++t) {
    ticks.index[t] = 0;
    ticks.time[t] = 0.0;
  }
  schedule(0.0, sim::kControl, [this] { control_tick(); });
  communication_index = 1;
  schedule(scenario.communication.period, sim::kCommunication, [this] { communication_tick(); });
  schedule(scenario.horizon, sim::kHorizon, [this] { finish(1); });
  if (victims.empty()) finish(0);
}

void Simulator::Impl::run_loop() {
  engine::run_hybrid(queue, *this);
  end_episode();
}

// A stop at a decision leaves the loop between two events; starting it again there goes on
// exactly as the uninterrupted loop would (it keeps no state of its own).
void Simulator::Impl::run_until_decision() {
  engine::run_hybrid(queue, *this);
  if (!paused) end_episode();
}

void Simulator::Impl::end_episode() {
  out->summary.length = now();
  for (const Victim& v : victims) out->summary.alive += v.in_play() ? 1 : 0;
  if (options.observer) options.observer->end(out->summary);
}

// The first guard crossing of any robot in (t0, t_end]: each robot's goal guard, looked for
// from its own state (pending in its tracker until advance()).
engine::GuardCrossing Simulator::Impl::locate(double t0, double t_end) {
  double t_star = t_end;
  for (RobotRuntime& rt : robots) {
    if (rt.ma.phase == Phase::moving) {
      rt.guards.locate(rt.ma.goal, t0, t_end, clock);
    } else {
      rt.guards.drop();
    }
    if (rt.guards.hit() && rt.guards.hit_time() < t_star) t_star = rt.guards.hit_time();
  }
  bool any = false;
  for (const RobotRuntime& rt : robots) any = any || (rt.guards.hit() && rt.guards.hit_time() == t_star);
  return {t_star, any};
}

// Time moved to t_star: the robots that cross there take their crossing state (the others
// stay lazily at theirs), then their crossings are handled in robot order.
void Simulator::Impl::advance(double t_star, bool crossing) {
  for (RobotRuntime& rt : robots) rt.guards.commit(t_star);
  notify_step(false);
  if (!crossing) return;
  out->summary.guard_events += 1;
  for (RobotRuntime& rt : robots)
    if (rt.guards.hit()) on_goal_reached(rt, rt.guards.hit_goal());
}

void Simulator::Impl::finish(int reason) {
  if (done) return;
  done = true;
  EventRecord e = make_record(EventKind::episode_end);
  e.reason = reason;
  record(e);
}

void Simulator::Impl::check_end() {
  for (const Victim& v : victims)
    if (v.in_play()) return;
  finish(0);
}

void Simulator::Impl::become_critical(int v) {
  Victim& victim = victims[static_cast<std::size_t>(v)];
  if (!victim.in_play()) return;
  victim.critical = true;
  if (recording()) {
    EventRecord e = make_record(EventKind::critical);
    e.victim = v;
    record(e);
  }
}

void Simulator::Impl::death(int v) {
  Victim& victim = victims[static_cast<std::size_t>(v)];
  if (!victim.in_play()) return;
  const int carrier = victim.status == VictimStatus::carried ? victim.carrier : -1;
  victim.status = VictimStatus::dead;
  victim.carrier = -1;
  victim.end_time = now();
  out->summary.lost += 1;
  reward(-1.0);
  if (recording()) {
    EventRecord e = make_record(EventKind::death, carrier);
    e.victim = v;
    e.value = -1.0;
    record(e);
  }
  if (carrier >= 0) {
    RobotRuntime& rt = robot(carrier);
    rt.carrying.erase(std::find(rt.carrying.begin(), rt.carrying.end(), v));
    if (rt.ma.phase != Phase::idle) rt.ma.kind->on_carried_victim_died(rt.context, v);
  }
  victim_gone(v);
  check_end();
}

Simulator::Simulator(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const Scenario& Simulator::scenario() const { return impl_->scenario; }
int Simulator::robot_count() const { return static_cast<int>(impl_->robots.size()); }
int Simulator::observation_count() const {
  int most = 0;
  for (const RobotInfo& r : impl_->infos) most = std::max(most, r.observation_count);
  return most;
}
int Simulator::observation_count(int robot) const {
  return impl_->scenario.robot_type(robot).observation_count(impl_->scenario.site_count());
}
int Simulator::macro_action_count(int robot) const { return impl_->scenario.robot_type(robot).macro_action_count(); }
const std::string& Simulator::type_name(int robot) const { return impl_->scenario.robot_type(robot).name(); }
int Simulator::type_index(int robot) const { return impl_->scenario.robots[static_cast<std::size_t>(robot)].type; }
double Simulator::discount() const { return impl_->scenario.discount; }
std::span<const RobotInfo> Simulator::robots() const { return impl_->infos; }

void Simulator::valid_macro_actions(int robot, int observation, std::span<bool> mask) const {
  const RobotType& type = impl_->scenario.robot_type(robot);
  type.initiation_mask(decode_observation(observation, impl_->scenario.site_count(), type.self_state_count()), mask);
}

EpisodeResult Simulator::run(std::uint64_t seed, std::uint64_t episode, Policy& policy, const RunOptions& options) {
  EpisodeResult out;
  run(seed, episode, policy, options, out);
  return out;
}

void Simulator::run(std::uint64_t seed, std::uint64_t episode, Policy& policy, const RunOptions& options,
                    EpisodeResult& out) {
  if (options.fixed_step && !(options.step > 0.0)) throw std::invalid_argument("Simulator::run: step must be positive");
  Impl& s = *impl_;
  s.policy = &policy;
  s.out = &out;
  s.options = options;
  s.stepping = false;
  s.paused = false;
  s.begin(seed, episode);
  s.run_loop();
  s.policy = nullptr;
  s.out = nullptr;
}

void Simulator::start(std::uint64_t seed, std::uint64_t episode, const RunOptions& options, EpisodeResult& out) {
  if (options.fixed_step && !(options.step > 0.0)) throw std::invalid_argument("Simulator::start: step must be positive");
  Impl& s = *impl_;
  s.policy = nullptr;
  s.out = &out;
  s.options = options;
  s.stepping = true;
  s.paused = false;
  s.begin(seed, episode);
  s.run_until_decision();
}

bool Simulator::deciding() const { return impl_->stepping && impl_->paused; }
bool Simulator::episode_over() const { return impl_->stepping && impl_->out && !impl_->paused; }

const DecisionContext& Simulator::pending() const {
  if (!deciding()) throw std::logic_error("Simulator::pending: no decision is pending");
  return impl_->pending;
}

void Simulator::choose(PolicyChoice choice) {
  if (!deciding()) throw std::logic_error("Simulator::choose: no decision is pending");
  Impl& s = *impl_;
  const DecisionContext& c = s.pending;
  if (choice.macro_action < 0 || choice.macro_action >= static_cast<int>(c.valid.size()) ||
      !c.valid[static_cast<std::size_t>(choice.macro_action)])
    throw std::invalid_argument("macro-action " + std::to_string(choice.macro_action) + " for robot " +
                                std::to_string(c.robot) + " is not in its initiation set");
  if (!(choice.probability > 0.0 && choice.probability <= 1.0))
    throw std::invalid_argument("the probability of a choice must be in (0, 1]");
  s.paused = false;
  s.apply_choice(c.robot, c.observation, choice);
  s.run_until_decision();
}

double Simulator::now() const { return impl_->now(); }

std::span<const RobotSnapshot> Simulator::snapshot() {
  impl_->update_snapshots();
  return impl_->snapshots;
}

std::span<const Victim> Simulator::victims() const { return impl_->victims; }

}  // namespace models
