// SAR simulator throughput: episodes per second on one core (default scenario, both variants,
// random policy), event-driven beside the fixed-step reference on the same episodes, and
// heap allocations per episode in steady state. Not a test: timings depend on the machine.
// Times are thread CPU times, best of three repetitions (the machine may be shared).
//
// The event-driven run locates guard crossings to the scenario's time tolerance (1e-9 s) and
// puts deaths at their exact times; a fixed-step run has errors up to its step. Steps 1e-2,
// 1e-3 (the resolution of the reference test) and 1e-4 are measured; the cost of a step that
// matched the event-driven accuracy is extrapolated from the two finest (cost = a + b / step:
// control ticks cost the same in both runs, the stepping grows as 1 / step).
//
// usage: bench_sim [scenario dir] [episodes]
#include <time.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

#include "models/policies/random_policy.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"

namespace {

std::atomic<long long> g_allocations{0};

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

Run run(const models::Scenario& s, int episodes, const models::RunOptions& options) {
  models::Simulator sim(s);
  models::RandomPolicy policy;
  models::EpisodeResult out;
  // Warm-up: buffers reach their steady-state sizes.
  for (int k = 0; k < 3; ++k) sim.run(1, static_cast<std::uint64_t>(k), policy, options, out);
  Run r;
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    double length = 0.0;
    const long long a0 = g_allocations.load();
    const double t0 = cpu_seconds();
    for (int k = 0; k < episodes; ++k) {
      sim.run(1, static_cast<std::uint64_t>(k), policy, options, out);
      length += out.summary.length;
    }
    best = std::min(best, cpu_seconds() - t0);
    r.allocations_per_episode = static_cast<double>(g_allocations.load() - a0) / episodes;
    r.mean_length = length / episodes;
  }
  r.seconds_per_episode = best / episodes;
  return r;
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
  std::printf("SAR simulator, random policy, one core (thread CPU time, best of 3)\n\n");
  for (const char* name : {"sar", "sar-obstacles"}) {
    const models::Scenario s = models::load_scenario(dir + "/" + name + ".json");
    const models::RunOptions exact;
    const Run e = run(s, episodes, exact);
    std::printf("%s (%d episodes, mean length %.1f s)\n", name, episodes, e.mean_length);
    std::printf("  event-driven          %7.0f episodes/s  (%.3f ms/episode, %.0f heap allocations/episode)\n",
                1.0 / e.seconds_per_episode, 1e3 * e.seconds_per_episode, e.allocations_per_episode);
    const double steps[3] = {1e-2, 1e-3, 1e-4};
    double cost[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < 3; ++i) {
      models::RunOptions ref;
      ref.fixed_step = true;
      ref.step = steps[i];
      const int n = i == 2 ? std::max(20, episodes / 5) : episodes;
      const Run f = run(s, n, ref);
      const Run same = n == episodes ? e : run(s, n, exact);  // the same episodes, event-driven
      cost[i] = f.seconds_per_episode;
      std::printf("  fixed-step %-7g    %7.0f episodes/s  (%.3f ms/episode)   its cost / event-driven cost = %.2f\n",
                  steps[i], 1.0 / f.seconds_per_episode, 1e3 * f.seconds_per_episode,
                  f.seconds_per_episode / same.seconds_per_episode);
    }
    const double b = (cost[2] - cost[1]) / (1.0 / steps[2] - 1.0 / steps[1]);
    const double a = cost[1] - b / steps[1];
    const double tol = s.simulation.time_tolerance;
    std::printf("  fixed-step at the event-driven accuracy (%g s), extrapolated: %.3g s/episode (%.1e x the event-driven)\n\n",
                tol, a + b / tol, (a + b / tol) / e.seconds_per_episode);
  }
  return 0;
}
