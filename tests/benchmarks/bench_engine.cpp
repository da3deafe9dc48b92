// Engine throughput: event queue (schedule + pop) and random streams. Prints ratios measured
// in one run, since absolute times on shared machines are noisy.
#include <chrono>
#include <cstdio>

#include "bench_timer.hpp"

#include "engine/event_queue.hpp"
#include "engine/random_stream.hpp"

namespace {
using bench::seconds;
}  // namespace

int main() {
  constexpr int kEvents = 2'000'000;
  long long sink = 0;
  // Hold model: a queue of 1000 pending events; each popped event schedules one more.
  const double t_queue = seconds([&] {
    engine::EventQueue q;
    engine::RandomStream rng(1, {});
    int remaining = kEvents;
    std::function<void()> hold = [&] {
      ++sink;
      if (--remaining > 0) q.schedule(q.now() + rng.uniform01(), static_cast<int>(sink & 3), hold);
    };
    for (int i = 0; i < 1000; ++i) q.schedule(rng.uniform01(), 0, hold);
    q.run_until_empty();
  });
  constexpr int kDraws = 20'000'000;
  double acc = 0;
  engine::RandomStream s(2, {1});
  const double t_uniform = seconds([&] {
    for (int i = 0; i < kDraws; ++i) acc += s.uniform01();
  });
  const double t_derive = seconds([&] {
    for (int i = 0; i < 200000; ++i) acc += engine::RandomStream(3, {static_cast<std::uint64_t>(i), 7}).uniform01();
  });
  std::printf("event queue (hold model, 1000 pending): %.3g events/s\n", (kEvents + 999) / t_queue);
  std::printf("uniform01 draws:                       %.3g draws/s\n", kDraws / t_uniform);
  std::printf("stream derivation + first draw:        %.3g streams/s\n", 200000 / t_derive);
  std::printf("ratio draws per event-queue event:     %.1f\n", (kDraws / t_uniform) / ((kEvents + 999) / t_queue));
  std::printf("(checksum %lld %.3f)\n", sink, acc);
  return 0;
}
