#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "models/policies/random_policy.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"

using namespace models;

TEST_CASE("simulator exposes what a learner needs", "[models][simulator]") {
  const Scenario& s = models_test::scenario("sar");
  Simulator sim(s);
  REQUIRE(sim.robot_count() == 4);
  REQUIRE(sim.observation_count() == 648);
  for (int r = 0; r < sim.robot_count(); ++r)
    REQUIRE(sim.macro_action_count(r) == (sim.type_name(r) == "ugv" ? 7 : 6));
  REQUIRE(sim.discount() == 0.99);
}

TEST_CASE("per episode: rewards, saved and lost match the deliveries and deaths in the event records",
          "[models][simulator]") {
  // The reference is counted from the event records (one delivery or death per victim at
  // most), not from the summary or reward log that the simulator computes itself.
  for (const char* name : {"sar", "sar-obstacles"}) {
    const Scenario& s = models_test::scenario(name);
    Simulator sim(s);
    RandomPolicy policy;
    RunOptions options;
    options.record_events = true;
    EpisodeResult out;
    int episodes_with_both = 0;
    for (std::uint64_t k = 0; k < 50; ++k) {
      CAPTURE(name, k, models_test::kRootSeed);
      sim.run(models_test::kRootSeed, k, policy, options, out);
      int deliveries = 0, deaths = 0;
      std::vector<int> fate(static_cast<std::size_t>(s.victims.count), 0);  // +1 delivered, -1 died
      std::vector<std::pair<double, double>> expected;                       // (time, +1 / -1)
      for (const EventRecord& e : out.events) {
        if (e.kind != EventKind::delivery && e.kind != EventKind::death) continue;
        const int sign = e.kind == EventKind::delivery ? 1 : -1;
        REQUIRE(e.victim >= 0);
        REQUIRE(e.victim < s.victims.count);
        REQUIRE(fate[static_cast<std::size_t>(e.victim)] == 0);  // a victim is delivered or dies once
        fate[static_cast<std::size_t>(e.victim)] = sign;
        (sign > 0 ? deliveries : deaths) += 1;
        expected.emplace_back(e.time, static_cast<double>(sign));
      }
      episodes_with_both += deliveries > 0 && deaths > 0 ? 1 : 0;
      REQUIRE(out.summary.saved == deliveries);
      REQUIRE(out.summary.lost == deaths);
      REQUIRE(out.summary.alive == s.victims.count - deliveries - deaths);
      // The reward log holds exactly these rewards, +1 per delivery and -1 per death, at their times.
      std::vector<std::pair<double, double>> logged;
      for (const auto& r : out.log.rewards) logged.emplace_back(r.time, r.value);
      std::sort(expected.begin(), expected.end());
      std::sort(logged.begin(), logged.end());
      REQUIRE(logged == expected);
      double discounted = 0.0;
      for (const auto& [t, v] : expected) discounted += std::pow(s.discount, t) * v;
      REQUIRE(out.summary.discounted_return == Approx(discounted).margin(1e-12));
      REQUIRE(out.summary.undiscounted_return == static_cast<double>(deliveries - deaths));
      REQUIRE(out.summary.length <= s.horizon);
      for (std::size_t i = 1; i < out.log.decisions.size(); ++i)
        REQUIRE(out.log.decisions[i - 1].time <= out.log.decisions[i].time);
    }
    REQUIRE(episodes_with_both > 0);  // the random policy both saves and loses victims
  }
}

TEST_CASE("sensing: the UAV reports presence only, UGVs report criticality; first observations are empty",
          "[models][simulator]") {
  const Scenario& s = models_test::scenario("sar");
  Simulator sim(s);
  RandomPolicy policy;
  int uav_at_victims = 0, ugv_critical = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy);
    for (std::size_t i = 0; i < out.log.decisions.size(); ++i) {
      const auto& d = out.log.decisions[i];
      const Observation o = decode_observation(d.observation, s.site_count());
      if (d.time == 0.0) REQUIRE(d.observation == 0);  // at the muster, nothing known yet
      if (sim.type_name(d.agent) == "uav") {
        REQUIRE(o.location_state <= 1);  // its own sensing: no health from the air
        uav_at_victims += (o.location != 0 && o.location_state == 1) ? 1 : 0;
      } else {
        ugv_critical += o.location_state == 2 ? 1 : 0;
      }
    }
  }
  REQUIRE(uav_at_victims > 100);
  REQUIRE(ugv_critical > 10);
}

TEST_CASE("observation noise replaces reported states by random ones", "[models][simulator]") {
  Scenario s = models_test::scenario("sar");
  s.observation_noise = 1.0;
  Simulator sim(s);
  RandomPolicy policy;
  int at_muster = 0, nonzero = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy);
    for (const auto& d : out.log.decisions) {
      const Observation o = decode_observation(d.observation, s.site_count());
      if (o.location != 0) continue;  // the muster never holds victims: its true state is 0
      ++at_muster;
      nonzero += o.location_state != 0 ? 1 : 0;
    }
  }
  // With noise 1 each report is uniform over {0, 1, 2}: about 2/3 non-zero.
  REQUIRE(at_muster > 100);
  REQUIRE(nonzero > at_muster / 2);
  REQUIRE(nonzero < at_muster * 5 / 6);
}

TEST_CASE("stepping (start/choose) with a policy's choices gives run()'s episode bit for bit",
          "[models][simulator][stepping]") {
  // The reference is run() itself with the same policy; stepping hands the same decisions out one
  // at a time, and its traces (event records included) must be identical.
  for (const char* name : {"sar", "sar-obstacles"}) {
    const Scenario& s = models_test::scenario(name);
    Simulator sim(s);
    RunOptions options;
    options.record_events = true;
    for (std::uint64_t k = 0; k < 10; ++k) {
      CAPTURE(name, k);
      RandomPolicy reference;
      const EpisodeResult expected = sim.run(models_test::kRootSeed, k, reference, options);
      RandomPolicy policy;
      policy.begin_episode(EpisodeInfo{models_test::kRootSeed, k, sim.robots()});
      EpisodeResult out;
      sim.start(models_test::kRootSeed, k, options, out);
      int steps = 0;
      while (sim.deciding()) {
        REQUIRE(sim.now() == sim.pending().time);
        sim.choose(policy.decide(sim.pending()));
        ++steps;
      }
      REQUIRE(sim.episode_over());
      REQUIRE(steps == static_cast<int>(expected.log.decisions.size()));
      REQUIRE(out.log == expected.log);
      REQUIRE(out.summary.discounted_return == expected.summary.discounted_return);
      REQUIRE(out.summary.decisions == expected.summary.decisions);
      REQUIRE(out.summary.length == expected.summary.length);
      REQUIRE(out.events.size() == expected.events.size());
    }
  }
}

TEST_CASE("stepping refuses a macro-action outside the initiation set and changes nothing",
          "[models][simulator][stepping]") {
  const Scenario& s = models_test::scenario("sar");
  Simulator sim(s);
  REQUIRE_FALSE(sim.deciding());
  REQUIRE_THROWS_AS(sim.pending(), std::logic_error);
  EpisodeResult out;
  sim.start(3, 0, RunOptions{}, out);
  REQUIRE(sim.deciding());
  const DecisionContext c = sim.pending();
  const auto invalid = std::find(c.valid.begin(), c.valid.end(), false);
  REQUIRE(invalid != c.valid.end());
  const int m = static_cast<int>(invalid - c.valid.begin());
  REQUIRE_THROWS_WITH(sim.choose({m, 1.0}), "macro-action " + std::to_string(m) + " for robot " +
                                                std::to_string(c.robot) + " is not in its initiation set");
  REQUIRE_THROWS_AS(sim.choose({static_cast<int>(c.valid.size()), 1.0}), std::invalid_argument);
  REQUIRE_THROWS_WITH(sim.choose({static_cast<int>(std::find(c.valid.begin(), c.valid.end(), true) - c.valid.begin()), 0.0}),
                      "the probability of a choice must be in (0, 1]");
  REQUIRE(sim.deciding());
  REQUIRE(sim.pending().robot == c.robot);
  REQUIRE(out.log.decisions.empty());
}
