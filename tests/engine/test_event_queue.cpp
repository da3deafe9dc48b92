#include <algorithm>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/event_queue.hpp"
#include "engine/random_stream.hpp"

using engine::EventQueue;

TEST_CASE("simultaneous events pop in priority, then insertion order", "[event_queue]") {
  EventQueue q;
  std::vector<int> order;
  q.schedule(1.0, 2, [&] { order.push_back(0); });
  q.schedule(1.0, 1, [&] { order.push_back(1); });
  q.schedule(1.0, 2, [&] { order.push_back(2); });
  q.schedule(0.5, 9, [&] { order.push_back(3); });
  q.schedule(1.0, 1, [&] { order.push_back(4); });
  q.run_until_empty();
  CHECK(order == std::vector<int>{3, 1, 4, 0, 2});
  CHECK(q.now() == 1.0);
}

TEST_CASE("cancelled events never run", "[event_queue]") {
  EventQueue q;
  int ran = 0;
  auto a = q.schedule(1.0, 0, [&] { ran += 1; });
  auto b = q.schedule(2.0, 0, [&] { ran += 10; });
  q.schedule(0.5, 0, [&] { CHECK(q.cancel(b)); });
  CHECK(q.cancel(a));
  CHECK_FALSE(q.cancel(a));
  CHECK(q.size() == 2);
  q.run_until_empty();
  CHECK(ran == 0);
  CHECK(q.empty());
  CHECK_FALSE(q.is_pending(b));
}

TEST_CASE("run_until stops at the time and advances the clock", "[event_queue]") {
  EventQueue q;
  std::vector<double> times;
  for (double t : {0.5, 1.0, 1.5, 2.0}) q.schedule(t, 0, [&times, &q] { times.push_back(q.now()); });
  q.run_until(1.0);
  CHECK(times == std::vector<double>{0.5, 1.0});
  CHECK(q.now() == 1.0);
  q.run_until(1.7);
  CHECK(q.now() == 1.7);
  CHECK(times.size() == 3);
  CHECK_THROWS_AS(q.schedule(1.0, 0, [] {}), std::invalid_argument);
  int n = 0;
  q.schedule(3.0, 0, [&] { ++n; });
  q.run_while([&] { return n == 0; });
  CHECK(n == 0 + 1);
  CHECK(q.now() == 3.0);
}

TEST_CASE("events scheduled by events run in order", "[event_queue]") {
  EventQueue q;
  std::vector<double> times;
  std::function<void()> tick = [&] {
    times.push_back(q.now());
    if (q.now() < 4.5) q.schedule(q.now() + 1.0, 0, tick);
  };
  q.schedule(0.5, 0, tick);
  q.run_until_empty();
  CHECK(times == std::vector<double>{0.5, 1.5, 2.5, 3.5, 4.5});
}

TEST_CASE("property: random schedules pop in sorted (time, priority, sequence) order", "[event_queue]") {
  engine::RandomStream rng(20261214, {1});
  for (int round = 0; round < 50; ++round) {
    EventQueue q;
    struct Key { double time; int priority; engine::EventId id; };
    std::vector<Key> expected, popped;
    const int n = rng.uniform_int(1, 300);
    for (int i = 0; i < n; ++i) {
      // Few distinct times and priorities, so ties are common.
      const double t = static_cast<double>(rng.uniform_int(0, 10)) * 0.5;
      const int p = rng.uniform_int(0, 3);
      auto id = std::make_shared<engine::EventId>();
      *id = q.schedule(t, p, [&popped, &q, p, id] { popped.push_back({q.now(), p, *id}); });
      expected.push_back({t, p, *id});
    }
    // Cancel about a tenth of them.
    std::vector<Key> kept;
    for (const auto& k : expected)
      if (rng.bernoulli(0.1)) REQUIRE(q.cancel(k.id)); else kept.push_back(k);
    q.run_until_empty();
    std::sort(kept.begin(), kept.end(), [](const Key& a, const Key& b) {
      return engine::runs_before({a.time, a.priority, a.id}, {b.time, b.priority, b.id});
    });
    REQUIRE(popped.size() == kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) {
      REQUIRE(popped[i].time == kept[i].time);
      REQUIRE(popped[i].priority == kept[i].priority);
      REQUIRE(popped[i].id == kept[i].id);
    }
  }
}
