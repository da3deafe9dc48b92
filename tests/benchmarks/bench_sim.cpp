// SAR simulator throughput: episodes per second on one core (both scenarios, random and
// expert policies), event-driven beside the fixed-step reference on the same episodes, heap
// allocations per episode in steady state, and how many of the robots' control ticks leave
// the held input unchanged (the ticks a tick elision could skip without changing anything).
// Not a test: timings depend on the machine. Times are thread CPU times, best of three
// repetitions (the machine may be shared); compare the ratios, which come from one run.
//
// The event-driven run locates guard crossings to the scenario's time tolerance (1e-9 s) and
// puts deaths at their exact times; a fixed-step run has errors up to its step. Steps 1e-2,
// 1e-3 (the resolution of the reference test) and 1e-4 are measured with the random policy;
// the cost of a step that matched the event-driven accuracy is extrapolated from the two
// finest (cost = a + b / step: control ticks cost the same in both runs, the stepping grows as
// 1 / step).
//
// The control-law floor: the robots' states at every control tick of the event-driven run are
// recorded, and the calls that the spec's control law makes at every tick of every robot
// are replayed on them alone, in a tight loop over the recorded states: per UGV tick one noise
// draw, ORCA against the other ground robots and the walls, the Dubins tracking law and one
// exact flow over the period; per UAV tick the waypoint controller and one exact flow. The
// navigator's own steps (path following, the arc safety check, deadlock detection), the guard
// search, the event queue and the macro-action logic are left out, so the floor is below what
// any simulator that recomputes every tick's input can cost, and the episode rate it implies is
// an upper bound on such a simulator (ORCA's preferred velocity is the robot's heading at full
// speed, a stand-in for the path direction, computed outside the timed replay).
//
// usage: bench_sim [scenario dir] [episodes]
#include <time.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "engine/random_stream.hpp"
#include "models/motion/dubins_car.hpp"
#include "models/motion/orca.hpp"
#include "models/motion/quadrotor.hpp"
#include "models/policies/expert_policy.hpp"
#include "models/robots/uav.hpp"
#include "models/robots/ugv.hpp"
#include "models/policies/random_policy.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"

namespace {

std::atomic<long long> g_allocations{0};
// Where the control-law replay leaves its results, so that the compiler keeps the work.
volatile double g_replay_sink = 0.0;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Run {
  double seconds_per_episode = 0.0;
  double mean_length = 0.0;
  double allocations_per_episode = 0.0;
};

std::unique_ptr<models::Policy> make_policy(const models::Scenario& s, bool expert) {
  if (expert) return std::make_unique<models::ExpertPolicy>(s);
  return std::make_unique<models::RandomPolicy>();
}

Run run(const models::Scenario& s, bool expert, int episodes, const models::RunOptions& options) {
  models::Simulator sim(s);
  const std::unique_ptr<models::Policy> policy = make_policy(s, expert);
  models::EpisodeResult out;
  // Warm-up: buffers reach their steady-state sizes.
  for (int k = 0; k < 3; ++k) sim.run(1, static_cast<std::uint64_t>(k), *policy, options, out);
  Run r;
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    double length = 0.0;
    const long long a0 = g_allocations.load();
    const double t0 = cpu_seconds();
    for (int k = 0; k < episodes; ++k) {
      sim.run(1, static_cast<std::uint64_t>(k), *policy, options, out);
      length += out.summary.length;
    }
    best = std::min(best, cpu_seconds() - t0);
    r.allocations_per_episode = static_cast<double>(g_allocations.load() - a0) / episodes;
    r.mean_length = length / episodes;
  }
  r.seconds_per_episode = best / episodes;
  return r;
}

// Counts, over the robots' control ticks, those whose new held input equals (bit for bit) the
// one it replaces, and among them those holding a zero input (standing still); and those whose
// input moves by at most 1e-9 in every component (what a tick elision that tolerated rounding
// could skip at best).
class TickCounter final : public models::EpisodeObserver {
 public:
  long long ticks = 0, unchanged = 0, unchanged_zero = 0, nearly_unchanged = 0;
  // The same within 1e-9, per robot type (index as in the scenario): ticks, nearly unchanged.
  std::vector<long long> type_ticks, type_nearly_unchanged;
  void begin(const models::Scenario& s, std::uint64_t, std::uint64_t, std::span<const models::Victim>) override {
    previous_.clear();
    scenario_ = &s;
    type_ticks.resize(s.types.size(), 0);
    type_nearly_unchanged.resize(s.types.size(), 0);
  }
  void step(double, bool control_tick, std::span<const models::RobotSnapshot> robots,
            std::span<const models::Victim>) override {
    if (!control_tick) return;
    const bool first = previous_.empty();
    if (first) previous_.resize(robots.size());
    for (std::size_t r = 0; r < robots.size(); ++r) {
      const std::span<const double> in = robots[r].input;
      std::vector<double>& prev = previous_[r];
      if (!first) {
        ++ticks;
        if (prev.size() == in.size() && std::memcmp(prev.data(), in.data(), in.size() * sizeof(double)) == 0) {
          ++unchanged;
          if (std::all_of(in.begin(), in.end(), [](double v) { return v == 0.0; })) ++unchanged_zero;
        }
        bool near = prev.size() == in.size();
        for (std::size_t i = 0; near && i < in.size(); ++i) near = std::abs(in[i] - prev[i]) <= 1e-9;
        if (near) ++nearly_unchanged;
        const auto type = static_cast<std::size_t>(scenario_->robots[r].type);
        ++type_ticks[type];
        if (near) ++type_nearly_unchanged[type];
      }
      prev.assign(in.begin(), in.end());
    }
  }

 private:
  std::vector<std::vector<double>> previous_;
  const models::Scenario* scenario_ = nullptr;
};

// Runs episodes 0 .. episodes-1 event-driven with `observer` watching.
void observe(const models::Scenario& s, bool expert, int episodes, models::EpisodeObserver& observer) {
  models::Simulator sim(s);
  const std::unique_ptr<models::Policy> policy = make_policy(s, expert);
  models::EpisodeResult out;
  models::RunOptions options;
  options.observer = &observer;
  for (int k = 0; k < episodes; ++k) sim.run(1, static_cast<std::uint64_t>(k), *policy, options, out);
}

void count_ticks(const models::Scenario& s, bool expert, int episodes) {
  TickCounter counter;
  observe(s, expert, episodes, counter);
  const double n = static_cast<double>(std::max(1LL, counter.ticks));
  std::printf("    robot control ticks whose input is unchanged: %.1f%% (%.1f%% standing still, %.1f%% moving)\n",
              100.0 * static_cast<double>(counter.unchanged) / n, 100.0 * static_cast<double>(counter.unchanged_zero) / n,
              100.0 * static_cast<double>(counter.unchanged - counter.unchanged_zero) / n);
  std::printf("    ... within 1e-9 of the input it replaces: %.1f%% (", 100.0 * static_cast<double>(counter.nearly_unchanged) / n);
  for (std::size_t t = 0; t < s.types.size(); ++t)
    std::printf("%s%s %.1f%%", t ? ", " : "", s.types[t]->name().c_str(),
                100.0 * static_cast<double>(counter.type_nearly_unchanged[t]) /
                    static_cast<double>(std::max(1LL, counter.type_ticks[t])));
  std::printf(")\n");
}

// Every robot's state, planar velocity and heading direction at every control tick (after the
// new inputs are applied: the state the next tick's control law starts from). The heading
// direction, ORCA's stand-in preferred direction, is computed here so that the replay does not
// pay for a sine and cosine the simulator does not compute.
class TickRecorder final : public models::EpisodeObserver {
 public:
  struct Tick {
    std::vector<double> state;  // per robot, concatenated
    std::vector<models::Vec2> velocity, forward;
  };
  std::vector<Tick> ticks;
  void step(double, bool control_tick, std::span<const models::RobotSnapshot> robots,
            std::span<const models::Victim>) override {
    if (!control_tick) return;
    Tick t;
    for (const models::RobotSnapshot& r : robots) {
      const std::vector<double>& x = r.body->state();
      t.state.insert(t.state.end(), x.begin(), x.end());
      t.velocity.push_back(r.body->velocity());
      const double h = r.body->heading();
      t.forward.emplace_back(std::cos(h), std::sin(h));
    }
    ticks.push_back(std::move(t));
  }
};

// Seconds per episode of the control law's per-tick calls alone, replayed on the recorded
// states (best of 3; see the comment at the top).
double control_law_floor(const models::Scenario& s, bool expert, int episodes) {
  TickRecorder recorder;
  observe(s, expert, episodes, recorder);

  std::vector<models::Rect> walls = s.walls;
  for (const models::Rect& r : models::motion::boundary_walls(s.world)) walls.push_back(r);
  const std::size_t n = static_cast<std::size_t>(s.robot_count());
  std::vector<const models::UgvType*> ugv(n, nullptr);
  std::vector<const models::UavType*> uav(n, nullptr);
  std::vector<std::size_t> offset(n + 1, 0);
  for (std::size_t r = 0; r < n; ++r) {
    const models::RobotType& type = s.robot_type(static_cast<int>(r));
    ugv[r] = dynamic_cast<const models::UgvType*>(&type);
    uav[r] = dynamic_cast<const models::UavType*>(&type);
    offset[r + 1] = offset[r] + (ugv[r] ? std::size_t{3} : static_cast<std::size_t>(models::motion::quad_dimension));
  }
  std::vector<engine::RandomStream> streams;
  for (std::size_t r = 0; r < n; ++r) streams.emplace_back(1, std::initializer_list<std::uint64_t>{r});
  std::vector<models::motion::NearHoverQuadrotor> quads;  // one per UAV, built once as in the simulator
  std::vector<std::size_t> quad_of(n, 0);
  for (std::size_t r = 0; r < n; ++r)
    if (uav[r] != nullptr) {
      quad_of[r] = quads.size();
      quads.emplace_back(uav[r]->params().quadrotor);
    }
  models::motion::OrcaWorkspace workspace;
  std::vector<models::motion::OrcaNeighbor> neighbors;
  std::vector<double> next(models::motion::quad_dimension);
  double sink = 0.0, best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    const double t0 = cpu_seconds();
    for (const TickRecorder::Tick& t : recorder.ticks) {
      for (std::size_t r = 0; r < n; ++r) {
        const std::span<const double> x(t.state.data() + offset[r], offset[r + 1] - offset[r]);
        const models::Vec2 p(x[0], x[1]);
        if (ugv[r] != nullptr) {
          const models::UgvParams& u = ugv[r]->params();
          const double factor = u.speed_noise > 0.0 ? streams[r].uniform(1.0 - u.speed_noise, 1.0) : 1.0;
          models::motion::DubinsLimits limits = u.navigator.limits;
          limits.max_speed *= factor;
          neighbors.clear();
          for (std::size_t j = 0; j < n; ++j)
            if (j != r && ugv[j] != nullptr)
              neighbors.push_back({{t.state[offset[j]], t.state[offset[j] + 1]}, t.velocity[j], ugv[j]->traits().radius});
          const models::Vec2 preferred = limits.max_speed * t.forward[r];
          const models::Vec2 v = models::motion::orca_velocity(p, t.velocity[r], u.navigator.radius + u.navigator.orca_margin,
                                                               limits.max_speed, preferred, neighbors, walls,
                                                               u.navigator.orca, u.traits.control_period, workspace);
          const models::motion::DubinsCar car(
              models::motion::track_velocity(p, x[2], v, limits, u.traits.control_period));
          car.flow(x, u.traits.control_period, std::span<double>(next.data(), 3));
        } else if (uav[r] != nullptr) {
          models::motion::NearHoverQuadrotor& quad = quads[quad_of[r]];
          quad.set_command(models::motion::waypoint_control(x, p + t.velocity[r], uav[r]->params().quadrotor));
          quad.flow(x, uav[r]->traits().control_period, next);
        }
        sink += next[0];
      }
    }
    best = std::min(best, cpu_seconds() - t0);
  }
  g_replay_sink = sink;
  return best / episodes;
}

}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios";
  const int episodes = argc > 2 ? std::atoi(argv[2]) : 500;
  std::printf("SAR simulator, one core (thread CPU time, best of 3)\n\n");
  for (const char* name : {"sar", "sar-obstacles"}) {
    const models::Scenario s = models::load_scenario(dir + "/" + name + ".json");
    for (const bool expert : {false, true}) {
      const char* policy = expert ? "expert" : "random";
      const models::RunOptions exact;
      const Run e = run(s, expert, episodes, exact);
      std::printf("%s, %s policy (%d episodes, mean length %.1f s)\n", name, policy, episodes, e.mean_length);
      std::printf("  event-driven          %7.0f episodes/s/core  (%.3f ms/episode, %.1f heap allocations/episode)\n",
                  1.0 / e.seconds_per_episode, 1e3 * e.seconds_per_episode, e.allocations_per_episode);
      count_ticks(s, expert, std::max(20, episodes / 5));
      // At most 300 episodes are recorded for the replay (about 64 MB of states).
      const double floor = control_law_floor(s, expert, std::min(episodes, 300));
      std::printf("    control-law floor (the per-tick calls alone, replayed): %.3f ms/episode = %.0f%% of the "
                  "event-driven run;\n      no simulator that recomputes every tick's input runs more than %.0f "
                  "episodes/s/core here\n",
                  1e3 * floor, 100.0 * floor / e.seconds_per_episode, 1.0 / floor);
      const double steps[3] = {1e-2, 1e-3, 1e-4};
      double cost[3] = {0.0, 0.0, 0.0};
      const int measured = expert ? 1 : 3;  // the expert: 1e-2 only
      for (int i = 0; i < measured; ++i) {
        models::RunOptions ref;
        ref.fixed_step = true;
        ref.step = steps[i];
        const int n = i == 2 ? std::max(20, episodes / 5) : episodes;
        const Run f = run(s, expert, n, ref);
        const Run same = n == episodes ? e : run(s, expert, n, exact);  // the same episodes, event-driven
        cost[i] = f.seconds_per_episode;
        std::printf("  fixed-step %-7g    %7.0f episodes/s/core  (%.3f ms/episode)   its cost / event-driven cost = %.2f\n",
                    steps[i], 1.0 / f.seconds_per_episode, 1e3 * f.seconds_per_episode,
                    f.seconds_per_episode / same.seconds_per_episode);
      }
      if (measured == 3) {
        const double b = (cost[2] - cost[1]) / (1.0 / steps[2] - 1.0 / steps[1]);
        const double a = cost[1] - b / steps[1];
        const double tol = s.simulation.time_tolerance;
        std::printf("  fixed-step at the event-driven accuracy (%g s), extrapolated: %.3g s/episode (%.1e x the "
                    "event-driven)\n",
                    tol, a + b / tol, (a + b / tol) / e.seconds_per_episode);
      }
      std::printf("\n");
    }
  }
  return 0;
}
