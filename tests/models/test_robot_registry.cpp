// A new robot type needs one source file and its JSON: no edit to the engine, the simulator
// or the other types; and it may bring macro-actions of its own. The type here is the rover of
// tests/consumer/rover.{hpp,cpp}, one definition shared with the consumer project (which
// builds it against the installed package): a carrier driving straight at its goal that adds
// the macro-action "fetch" (a whole rescue from the muster). Everything below goes through
// the library's public interface: the registries, the scenario, the simulator, the policy
// boundary and the event records.
#include <catch2/catch.hpp>

#include <fstream>

#include <nlohmann/json.hpp>

#include "models/macro_action_kind_registry.hpp"
#include "models/policies/expert_policy.hpp"
#include "models/robot_registry.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"
#include "tests/consumer/rover.hpp"

using namespace models;

namespace {

Scenario rover_scenario() {
  std::ifstream in(models_test::scenario_path("sar"));
  nlohmann::json j = nlohmann::json::parse(in);
  j["robot_types"]["rover"] = {{"model", "rover"},         {"radius", 0.2},         {"speed", 2.0},
                               {"control_period", 0.25},   {"carry_capacity", 1},   {"pickup_distance", 0.3},
                               {"pickup_duration", 0.5},   {"dropoff_duration", 0.5}};
  j["robots"][0]["type"] = "rover";
  j["communication"]["ranges"].push_back({{"between", {"rover", "ugv"}}, {"range", 3.0}});
  return parse_scenario(j.dump(), "rover.json");
}

// The expert, except that the rover (robot 0) fetches whenever it may.
class FetchWhenOffered final : public Policy {
 public:
  FetchWhenOffered(const Scenario& s, int fetch) : expert_(s), fetch_(fetch) {}
  void begin_episode(const EpisodeInfo& info) override { expert_.begin_episode(info); }
  PolicyChoice decide(const DecisionContext& c) override {
    if (c.robot == 0 && c.valid[static_cast<std::size_t>(fetch_)]) return {fetch_, 1.0};
    return expert_.decide(c);
  }

 private:
  ExpertPolicy expert_;
  int fetch_;
};

}  // namespace

TEST_CASE("a robot type added from one source file and its JSON runs in the simulator", "[models][registry]") {
  const auto models = RobotTypeRegistry::instance().models();
  REQUIRE(std::find(models.begin(), models.end(), "rover") != models.end());
  const Scenario s = rover_scenario();
  REQUIRE(s.robot_type(0).model() == "rover");
  REQUIRE(s.robot_type(0).macro_action_count() == 8);  // the carrier's 7, then Fetch
  REQUIRE(s.communication.range(s.type_index("rover"), s.type_index("ugv")) == 3.0);
  Simulator sim(s);
  REQUIRE(sim.type_name(0) == "rover");
  ExpertPolicy expert(s);  // knows the built-in macro-actions only; never fetches
  RunOptions o;
  o.record_events = true;
  int rover_deliveries = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, expert, o);
    REQUIRE(out.summary.saved + out.summary.lost + out.summary.alive == s.victims.count);
    for (const EventRecord& e : out.events) {
      rover_deliveries += (e.kind == EventKind::delivery && e.robot == 0) ? 1 : 0;
      if (e.kind == EventKind::decision && e.robot == 0) REQUIRE(e.macro_action != 7);
    }
  }
  REQUIRE(rover_deliveries > 10);
}

TEST_CASE("a robot type's own macro-action is offered, initiated, terminates and has its completion effect",
          "[models][registry][macro]") {
  const auto ids = MacroActionRegistry::instance().ids();
  REQUIRE(std::find(ids.begin(), ids.end(), "fetch") != ids.end());
  const Scenario s = rover_scenario();
  const int fetch = 7;
  REQUIRE(s.robot_type(0).macro_actions()[fetch].is("fetch"));
  REQUIRE(macro_action_name(s.robot_type(0).macro_actions()[fetch]) == "Fetch");
  Simulator sim(s);

  // Offered: at the muster and empty-handed only (its initiation test), to the rover only.
  bool storage[8] = {};
  const std::span<bool> mask(storage);
  auto offered = [&](int self_state, int location) {
    Observation obs;
    obs.self_state = self_state;
    obs.location = location;
    obs.second_location = location;
    sim.valid_macro_actions(0, encode_observation(obs, s.site_count()), mask);
    return mask[fetch];
  };
  REQUIRE(offered(0, 0));
  REQUIRE_FALSE(offered(1, 0));
  REQUIRE_FALSE(offered(0, 3));
  REQUIRE(sim.macro_action_count(1) == 7);  // the UGVs do not have it

  FetchWhenOffered policy(s, fetch);
  RunOptions o;
  o.record_events = true;
  int initiated = 0, delivered = 0, ended_otherwise = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    const std::vector<EventRecord>& ev = out.events;
    for (std::size_t i = 0; i < ev.size(); ++i) {
      if (ev[i].kind != EventKind::decision || ev[i].robot != 0 || ev[i].macro_action != fetch) continue;
      // Initiated: decided at the muster, empty-handed.
      ++initiated;
      REQUIRE(ev[i].site == 0);
      // Terminates: the rover's next macro_action_end is this Fetch's (or the episode ends).
      std::size_t j = i + 1;
      std::vector<int> picked, delivered_here;
      while (j < ev.size() && !(ev[j].kind == EventKind::macro_action_end && ev[j].robot == 0) &&
             ev[j].kind != EventKind::episode_end) {
        if (ev[j].robot == 0 && ev[j].kind == EventKind::pickup) picked.push_back(ev[j].victim);
        if (ev[j].robot == 0 && ev[j].kind == EventKind::delivery) delivered_here.push_back(ev[j].victim);
        ++j;
      }
      REQUIRE(j < ev.size());
      if (ev[j].kind == EventKind::episode_end) continue;
      REQUIRE(ev[j].macro_action == fetch);
      if (ev[j].reason == static_cast<int>(EndReason::delivered)) {
        // The completion effect: the victim it picked up is delivered, +1, at the end's instant.
        ++delivered;
        REQUIRE(picked.size() == 1);
        REQUIRE(delivered_here == picked);
        REQUIRE(ev[j].victim == picked.front());
        REQUIRE(ev[j - 1].kind == EventKind::delivery);
        REQUIRE(ev[j - 1].time == ev[j].time);
        const bool rewarded = std::any_of(out.log.rewards.begin(), out.log.rewards.end(), [&](const engine::Reward& r) {
          return r.time == ev[j].time && r.value == 1.0;
        });
        REQUIRE(rewarded);
      } else {
        ++ended_otherwise;
        REQUIRE(delivered_here.empty());
      }
    }
  }
  REQUIRE(initiated > 20);
  REQUIRE(delivered > 10);
  INFO("fetches that ended otherwise: " << ended_otherwise);
  REQUIRE(initiated >= delivered + ended_otherwise);
}

TEST_CASE("registering a model or a macro-action twice is an error", "[models][registry]") {
  REQUIRE_THROWS_AS(RobotTypeRegistry::instance().add("rover", &rover::make_rover_type), std::logic_error);
  const MacroActionKind* fetch = MacroActionRegistry::instance().find("fetch");
  REQUIRE(fetch != nullptr);
  REQUIRE_THROWS_AS(MacroActionRegistry::instance().add(
                        std::shared_ptr<const MacroActionKind>(fetch, [](const MacroActionKind*) {})),
                    std::logic_error);
  REQUIRE_THROWS_AS(make_macro_action("no_such_macro_action"), std::logic_error);
}

namespace {

// The heavy robot of tests/consumer/heavy.cpp: the committed UGV's numbers with capacity 2 at
// half speed, waiting 5 s with its own macro-action.
nlohmann::json heavy_json() {
  std::ifstream in(models_test::scenario_path("sar"));
  nlohmann::json j = nlohmann::json::parse(in);
  nlohmann::json h = j["robot_types"]["ugv"];
  h["model"] = "heavy";
  h["carry_capacity"] = 2;
  h["max_speed"] = 0.5;
  h["wait_seconds"] = 5;
  j["robot_types"]["heavy"] = h;
  j["robots"][0]["type"] = "heavy";
  j["communication"]["ranges"].push_back({{"between", {"heavy", "ugv"}}, {"range", 3.0}});
  j["communication"]["ranges"].push_back({{"between", {"heavy", "uav"}}, {"range", 6.0}});
  return j;
}

// Robot 0 waits at every decision; the others follow the expert.
class AlwaysWait final : public Policy {
 public:
  AlwaysWait(const Scenario& s, int wait) : expert_(s), wait_(wait) {}
  void begin_episode(const EpisodeInfo& info) override { expert_.begin_episode(info); }
  PolicyChoice decide(const DecisionContext& c) override {
    if (c.robot == 0) return {wait_, 1.0};
    return expert_.decide(c);
  }

 private:
  ExpertPolicy expert_;
  int wait_;
};

}  // namespace

TEST_CASE("a UGV-based type from a short file: the UGV's reader and body, a wait of its own", "[models][registry]") {
  const Scenario s = parse_scenario(heavy_json().dump(), "heavy.json");
  const RobotType& heavy = s.robot_type(0);
  REQUIRE(heavy.model() == "heavy");
  REQUIRE(heavy.traits().carry_capacity == 2);
  REQUIRE(heavy.traits().max_speed == 0.5);
  REQUIRE(heavy.macro_action_count() == 8);  // the carrier's 7, then wait
  const MacroAction& wait = heavy.macro_actions()[7];
  REQUIRE(wait.is("wait"));
  REQUIRE(wait.kind->parameter_name() == "seconds");
  REQUIRE(wait.parameter == 5);
  REQUIRE(macro_action_name(wait) == "wait(seconds=5)");
  // The paper's kinds keep their labels and name their parameter.
  REQUIRE(macro_action_name(heavy.macro_actions()[2]) == "GoToSite(1)");
  REQUIRE(heavy.macro_actions()[2].kind->parameter_name() == "site");
  REQUIRE(heavy.macro_actions()[2].parameter == 1);
  // The UGV's body: a Dubins car state (x, y, heading).
  REQUIRE(heavy.make_body()->system().dimension() == 3);

  // A wait lasts its 5 s standing still and ends with the plain completion.
  Simulator sim(s);
  AlwaysWait policy(s, 7);
  RunOptions o;
  o.record_events = true;
  const EpisodeResult r = sim.run(models_test::kRootSeed, 0, policy, o);
  double started = -1.0;
  int completed = 0;
  for (const EventRecord& e : r.events) {
    if (e.robot != 0) continue;
    if (e.kind == EventKind::decision) started = e.time;
    if (e.kind == EventKind::macro_action_end) {
      REQUIRE(e.reason == static_cast<int>(EndReason::completed));
      REQUIRE(e.time == Approx(started + 5.0).margin(1e-9));
      ++completed;
    }
  }
  REQUIRE(completed == static_cast<int>(r.summary.length / 5.0 + 1e-9));
  REQUIRE(std::string(end_reason_name(EndReason::completed)) == "completed");
}

TEST_CASE("an unknown key of a robot type lists the known keys", "[models][registry][input]") {
  nlohmann::json j = heavy_json();
  j["robot_types"]["heavy"]["capacity"] = 2;
  CHECK_THROWS_WITH(parse_scenario(j.dump(), "heavy.json"),
                    "heavy.json: robot_types.heavy.capacity: unknown key (known keys: \"model\", \"radius\", "
                    "\"senses_health\", \"carry_capacity\", \"control_period\", \"max_speed\", \"pickup_distance\", "
                    "\"pickup_duration\", \"dropoff_duration\", \"expert_when_partly_loaded\", \"speed_noise\", "
                    "\"min_turning_radius\", \"orca\", \"navigation\", \"planner\", \"wait_seconds\")");
  j = heavy_json();
  j["robot_types"]["ugv"]["orca"]["range"] = 1;
  CHECK_THROWS_WITH(parse_scenario(j.dump(), "heavy.json"),
                    "heavy.json: robot_types.ugv.orca.range: unknown key (known keys: \"neighbor_distance\", "
                    "\"time_horizon\", \"obstacle_time_horizon\", \"margin\")");
}

TEST_CASE("a pair of robot types without a communication range is allowed, and warned about", "[models][registry]") {
  nlohmann::json j = heavy_json();
  j["communication"]["ranges"].erase(3);  // heavy-uav
  const Scenario s = parse_scenario(j.dump(), "heavy.json");
  REQUIRE(s.communication.range(s.type_index("heavy"), s.type_index("uav")) < 0.0);
  REQUIRE(s.warnings == std::vector<std::string>{"heavy.json: communication.ranges: no range for the pair of types "
                                                 "(heavy, uav), so their robots never communicate"});
  // The committed scenario: one UAV, so the missing (uav, uav) pair is no pair of robots.
  REQUIRE(parse_scenario(heavy_json().dump(), "heavy.json").warnings.empty());
}
