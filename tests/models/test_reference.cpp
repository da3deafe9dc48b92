// The event-driven run (exact flows, guard crossings by bisection, deaths at their exact
// times) against the fixed-step reference (guards sampled every 1e-3 s, event times rounded
// up to that grid): the same sequence of discrete events, with times within 1e-2 s.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "models/policies/behaviour_policy.hpp"
#include "models/policies/random_policy.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"

using namespace models;

namespace {

bool same_event(const EventRecord& a, const EventRecord& b) {
  return a.kind == b.kind && a.robot == b.robot && a.other_robot == b.other_robot && a.victim == b.victim &&
         a.site == b.site && a.macro_action == b.macro_action && a.observation == b.observation &&
         a.reason == b.reason && a.probability == b.probability && a.value == b.value;
}

std::string describe(const EventRecord& e) {
  std::ostringstream out;
  out << e.time << " " << event_kind_name(e.kind) << " robot " << e.robot << " other " << e.other_robot << " victim "
      << e.victim << " site " << e.site << " ma " << e.macro_action << " obs " << e.observation << " reason "
      << e.reason;
  return out.str();
}

// Matches every event of `a` with an unmatched event of `b` with the same content and a time
// within `tolerance` (events of one instant may come in another order, e.g. two robots'
// guard crossings found in the same step of the reference). Returns the index in `a` of the
// first event without a match, a.size() if `b` has events left over, or -1.
long first_mismatch(const std::vector<EventRecord>& a, const std::vector<EventRecord>& b, double tolerance,
                    double& worst_dt, int& reordered) {
  worst_dt = 0.0;
  reordered = 0;
  std::vector<bool> used(b.size(), false);
  std::size_t first_free = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (first_free < b.size() && used[first_free]) ++first_free;
    bool found = false;
    for (std::size_t j = first_free; j < b.size() && b[j].time <= a[i].time + tolerance; ++j) {
      if (used[j] || !same_event(a[i], b[j]) || std::abs(a[i].time - b[j].time) > tolerance) continue;
      used[j] = true;
      found = true;
      reordered += j != first_free ? 1 : 0;
      worst_dt = std::max(worst_dt, std::abs(a[i].time - b[j].time));
      break;
    }
    if (!found) return static_cast<long>(i);
  }
  return a.size() == b.size() ? -1 : static_cast<long>(a.size());
}

// True when the event-driven run has, near event i, two events at distinct instants closer
// than two reference steps: the reference puts them into one step and cannot order them (a
// race it cannot resolve, e.g. a robot entering a site 0.4 ms before another picks up the
// last victim there).
bool race_near(const std::vector<EventRecord>& a, std::size_t i, double step) {
  for (std::size_t j = (i > 20 ? i - 20 : 0); j < std::min(a.size(), i + 20); ++j)
    for (std::size_t k = j + 1; k < std::min(a.size(), i + 20); ++k)
      if (a[k].time != a[j].time && std::abs(a[k].time - a[j].time) <= 2.0 * step &&
          std::abs(a[j].time - a[i].time) <= 2.0 * step)
        return true;
  return false;
}

}  // namespace

TEST_CASE("event-driven and fixed-step reference runs give the same discrete events", "[models][reference]") {
  constexpr int episodes = 60;
  constexpr double step = 1e-3;
  for (const char* name : {"sar", "sar-obstacles"}) {
    const Scenario& s = models_test::scenario(name);
    Simulator sim(s);
    RunOptions exact, reference;
    exact.record_events = reference.record_events = true;
    reference.fixed_step = true;
    reference.step = step;
    int compared = 0, matching = 0, races = 0;
    double worst = 0.0;
    for (std::uint64_t k = 0; k < episodes; ++k) {
      BehaviourPolicy p1(s, 0.5), p2(s, 0.5);
      const EpisodeResult a = sim.run(models_test::kRootSeed, k, p1, exact);
      const EpisodeResult b = sim.run(models_test::kRootSeed, k, p2, reference);
      double worst_dt = 0.0;
      int reordered = 0;
      const long i = first_mismatch(a.events, b.events, 1e-2, worst_dt, reordered);
      compared += static_cast<int>(a.events.size());
      worst = std::max(worst, worst_dt);
      if (i < 0) {
        ++matching;
        REQUIRE(a.log.decisions.size() == b.log.decisions.size());
        continue;
      }
      // A mismatch is allowed only where the reference's resolution cannot order two events.
      const bool race = i < static_cast<long>(a.events.size()) && race_near(a.events, static_cast<std::size_t>(i), step);
      CAPTURE(name, k, models_test::kRootSeed, a.events.size(), b.events.size(), worst_dt, reordered);
      INFO("first event of the event-driven run without a match in the reference: event "
           << i << ": "
           << (i < static_cast<long>(a.events.size()) ? describe(a.events[static_cast<std::size_t>(i)])
                                                       : "(none: the reference has more events)"));
      REQUIRE(race);
      ++races;
    }
    CAPTURE(name, compared, matching, races, worst);
    REQUIRE(compared > 10000);
    REQUIRE(matching >= episodes - 2);
    REQUIRE(worst <= 1.5 * step);
  }
}
