#include <catch2/catch.hpp>

#include "models/policies/random_policy.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"

using namespace models;

TEST_CASE("decisions are asynchronous: a robot decides only when its own macro-action ends", "[models][macro]") {
  const Scenario& s = models_test::scenario("sar-obstacles");
  Simulator sim(s);
  RandomPolicy policy;
  RunOptions o;
  o.record_events = true;
  for (std::uint64_t k = 0; k < 30; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    std::vector<int> pending(static_cast<std::size_t>(s.robot_count()), 1);  // every robot decides at t = 0
    std::vector<double> end_time(static_cast<std::size_t>(s.robot_count()), 0.0);
    bool asynchronous = false;
    double last_decision_time = -1.0;
    for (const EventRecord& e : out.events) {
      if (e.kind == EventKind::macro_action_end) {
        REQUIRE(pending[static_cast<std::size_t>(e.robot)] == 0);
        pending[static_cast<std::size_t>(e.robot)] = 1;
        end_time[static_cast<std::size_t>(e.robot)] = e.time;
      } else if (e.kind == EventKind::decision) {
        REQUIRE(pending[static_cast<std::size_t>(e.robot)] == 1);
        REQUIRE(e.time == end_time[static_cast<std::size_t>(e.robot)]);  // decided at the end instant
        pending[static_cast<std::size_t>(e.robot)] = 0;
        if (e.time > 0.0 && e.time != last_decision_time) asynchronous = true;
        last_decision_time = e.time;
      }
    }
    REQUIRE(asynchronous);
    // The log has exactly the decisions of the events.
    REQUIRE(out.log.decisions.size() ==
            static_cast<std::size_t>(std::count_if(out.events.begin(), out.events.end(),
                                                   [](const EventRecord& e) { return e.kind == EventKind::decision; })));
  }
}

TEST_CASE("macro-actions end at their timeout", "[models][macro]") {
  Scenario s = models_test::scenario("sar");
  s.macro_action_timeout = 3.0;  // shorter than any trip between sites
  Simulator sim(s);
  RandomPolicy policy;
  RunOptions o;
  o.record_events = true;
  int timeouts = 0;
  for (std::uint64_t k = 0; k < 10; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    std::vector<double> started(static_cast<std::size_t>(s.robot_count()), 0.0);
    for (const EventRecord& e : out.events) {
      if (e.kind == EventKind::decision) started[static_cast<std::size_t>(e.robot)] = e.time;
      if (e.kind == EventKind::macro_action_end) {
        REQUIRE(e.time - started[static_cast<std::size_t>(e.robot)] <= 3.0 + 1e-9);
        if (e.reason == static_cast<int>(EndReason::timeout)) {
          ++timeouts;
          REQUIRE(e.time - started[static_cast<std::size_t>(e.robot)] == Approx(3.0));
        }
      }
    }
  }
  REQUIRE(timeouts > 50);
}

TEST_CASE("GoToSite ends inside the target site and the initiation sets hold at every decision", "[models][macro]") {
  const Scenario& s = models_test::scenario("sar-obstacles");
  Simulator sim(s);
  RandomPolicy policy;
  RunOptions o;
  o.record_events = true;
  for (std::uint64_t k = 0; k < 30; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    for (const auto& d : out.log.decisions) {
      const Observation obs = decode_observation(d.observation, s.site_count());
      const MacroAction& m = s.robot_type(d.agent).macro_actions()[static_cast<std::size_t>(d.action)];
      const bool carrier = s.robot_type(d.agent).traits().carry_capacity > 0;
      if (m.is("go_to_muster")) {
        REQUIRE((carrier ? obs.self_state == 1 : obs.location != 0));
      } else if (m.is("pick_up")) {
        REQUIRE(carrier);
        REQUIRE(obs.self_state == 0);
        REQUIRE(obs.location != 0);
        REQUIRE(obs.location_state >= 1);
      } else {
        REQUIRE(m.is("go_to_site"));
        REQUIRE(m.parameter != obs.location);
      }
    }
    // Every arrival (a site entry) ends the macro-action at the same instant, as "arrived" or
    // (holding, at the muster) after the drop-off.
    for (std::size_t i = 0; i < out.events.size(); ++i) {
      if (out.events[i].kind != EventKind::site_entry) continue;
      REQUIRE(i + 1 < out.events.size());
      const EventRecord& next = out.events[i + 1];
      REQUIRE(next.time == out.events[i].time);
      REQUIRE(next.robot == out.events[i].robot);
      REQUIRE((next.kind == EventKind::macro_action_end || next.kind == EventKind::dropoff_start));
    }
  }
}
