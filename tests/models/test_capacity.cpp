// A carry capacity above 1 means what it says: the robot observes how many victims it carries
// (0 .. capacity), PickUp is valid while it carries fewer than its capacity, a drop-off
// delivers all it carries, and the expert's rule for a partly loaded carrier is its type's
// field. The capacity-2 robot is a JSON-only variant of the UGV (tests/capacity_fixture.hpp).
#include <catch2/catch.hpp>

#include <algorithm>

#include "models/policies/expert_policy.hpp"
#include "models/simulator.hpp"
#include "tests/capacity_fixture.hpp"

using namespace models;
using capacity_fixture::capacity_scenario;

namespace {

std::vector<EventRecord> of_kind(const EpisodeResult& r, EventKind k) {
  std::vector<EventRecord> out;
  for (const EventRecord& e : r.events)
    if (e.kind == k) out.push_back(e);
  return out;
}

}  // namespace

TEST_CASE("a capacity-2 robot observes 0, 1 or 2 carried: 3 x 9 s^2 observations", "[models][capacity]") {
  const Scenario s = capacity_scenario();
  REQUIRE(s.robot_type(0).model() == "ugv");
  REQUIRE(s.robot_type(0).traits().carry_capacity == 2);
  const Simulator sim(s);
  REQUIRE(sim.observation_count(0) == 3 * 9 * 6 * 6);  // 972
  REQUIRE(sim.robots()[0].observation_count == 972);
  // The committed UGV and UAV keep the paper's 18 s^2.
  const Scenario paper = parse_scenario(capacity_fixture::capacity_json().dump(), "x.json");
  REQUIRE(paper.type_index("ugv") >= 0);
  REQUIRE(paper.types[static_cast<std::size_t>(paper.type_index("ugv"))]->observation_count(6) == 648);
  REQUIRE(paper.types[static_cast<std::size_t>(paper.type_index("uav"))]->observation_count(6) == 648);

  // Initiation sets by the number carried, at a victim site with victims (state 1).
  const int pick_up = 1, go_to_muster = 0;
  bool storage[7] = {};
  auto valid = [&](int carried) {
    Observation o{carried, 3, 1, 3, 1};
    sim.valid_macro_actions(0, encode_observation(o, 6, 3), std::span<bool>(storage));
    return std::pair<bool, bool>{storage[pick_up], storage[go_to_muster]};
  };
  REQUIRE(valid(0) == std::pair<bool, bool>{true, false});
  REQUIRE(valid(1) == std::pair<bool, bool>{true, true});   // room for one more
  REQUIRE(valid(2) == std::pair<bool, bool>{false, true});  // full
  // Index 2 x 324 + ... lies beyond the paper's 648: decoding needs the robot's own count.
  REQUIRE_THROWS_AS(decode_observation(700, 6), std::out_of_range);
  REQUIRE(decode_observation(700, 6, 3).self_state == 2);
}

TEST_CASE("a capacity-2 robot on a scripted episode carries two and delivers both", "[models][capacity]") {
  const Scenario s = capacity_scenario();
  Simulator sim(s);
  capacity_fixture::Scripted policy(s, capacity_fixture::kTwoVictims);
  RunOptions options;
  options.record_events = true;
  const EpisodeResult r = sim.run(3, 0, policy, options);

  // Decisions observed 0, 0, 1, 2 carried (GoToSite, PickUp, PickUp, GoToMuster).
  const auto decisions = of_kind(r, EventKind::decision);
  REQUIRE(decisions.size() == 4);
  const int expected_self[] = {0, 0, 1, 2};
  for (std::size_t i = 0; i < 4; ++i)
    CHECK(decode_observation(decisions[i].observation, 6, 3).self_state == expected_self[i]);
  // Both victims picked up, one after the other, then both delivered in the one drop-off.
  const auto pickups = of_kind(r, EventKind::pickup);
  REQUIRE(pickups.size() == 2);
  REQUIRE(pickups[0].victim != pickups[1].victim);
  const auto deliveries = of_kind(r, EventKind::delivery);
  REQUIRE(deliveries.size() == 2);
  REQUIRE(deliveries[0].time == deliveries[1].time);
  REQUIRE(deliveries[0].victim == pickups[0].victim);
  REQUIRE(deliveries[1].victim == pickups[1].victim);
  REQUIRE(of_kind(r, EventKind::dropoff_start).size() == 1);
  REQUIRE(r.summary.saved == 2);
  REQUIRE(r.summary.lost == 0);
  // +1 each at the drop-off's end: gamma^t + gamma^t.
  REQUIRE(r.summary.discounted_return == Approx(2.0 * std::pow(s.discount, deliveries[0].time)).epsilon(1e-12));
  const auto ends = of_kind(r, EventKind::macro_action_end);
  REQUIRE(ends.back().reason == static_cast<int>(EndReason::delivered));
}

TEST_CASE("the expert's rule for a partly loaded carrier is its type's field", "[models][capacity][policy]") {
  RunOptions options;
  options.record_events = true;
  // How many victims it picks up before its first delivery.
  auto carried_home = [&](const std::string& rule) {
    const Scenario s = capacity_scenario(rule);
    Simulator sim(s);
    ExpertPolicy expert(s);
    const EpisodeResult r = sim.run(3, 0, expert, options);
    int picked = 0;
    for (const EventRecord& e : r.events) {
      if (e.kind == EventKind::delivery) return picked;
      picked += e.kind == EventKind::pickup ? 1 : 0;
    }
    return -1;
  };
  // Default ("pick_up_here"): it picks up the second victim at the site, then goes home.
  CHECK(carried_home("") == 2);
  CHECK(carried_home("pick_up_here") == 2);
  // "deliver": home after the first pick-up.
  CHECK(carried_home("deliver") == 1);
  nlohmann::json j = capacity_fixture::capacity_json("fill");
  CHECK_THROWS_WITH(parse_scenario(j.dump(), "c.json"),
                    "c.json: robot_types.heavy.expert_when_partly_loaded: expected one of \"pick_up_here\", "
                    "\"deliver\", got \"fill\"");
}
