#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "models/robot_registry.hpp"
#include "models/scenario.hpp"
#include "test_helpers.hpp"

using namespace models;
using nlohmann::json;

namespace {

json default_json() {
  std::ifstream in(models_test::scenario_path("sar"));
  return json::parse(in);
}

// Parses a modified copy of the default scenario and returns the error message ("" if none).
std::string error_of(const json& doc) {
  try {
    parse_scenario(doc.dump(), "test.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("both scenario files load with the spec's defaults", "[models][scenario]") {
  for (const char* name : {"sar", "sar-obstacles"}) {
    const Scenario& s = models_test::scenario(name);
    CAPTURE(name);
    REQUIRE(s.site_count() == 6);
    REQUIRE(s.sites[0].name == "muster");
    REQUIRE(s.world.width() == 20.0);
    REQUIRE(s.world.height() == 10.0);
    REQUIRE(s.victims.count == 6);
    REQUIRE(s.victims.decay_rate == 0.01);
    REQUIRE(s.robot_count() == 4);
    int ugv = 0, uav = 0;
    for (int r = 0; r < s.robot_count(); ++r) {
      const RobotType& t = s.robot_type(r);
      if (t.name() == "ugv") {
        ++ugv;
        REQUIRE(t.macro_action_count() == 7);
      } else {
        ++uav;
        REQUIRE(t.name() == "uav");
        REQUIRE(t.macro_action_count() == 6);
      }
    }
    REQUIRE(ugv == 3);
    REQUIRE(uav == 1);
    const int ti_ugv = s.type_index("ugv"), ti_uav = s.type_index("uav");
    REQUIRE(s.communication.range(ti_ugv, ti_ugv) == 3.0);
    REQUIRE(s.communication.range(ti_uav, ti_ugv) == 6.0);
    REQUIRE(s.communication.range(ti_ugv, ti_uav) == 6.0);
    REQUIRE(s.communication.range(ti_uav, ti_uav) < 0.0);
    REQUIRE(s.discount == 0.99);
    REQUIRE(s.horizon == 120.0);
  }
  REQUIRE(models_test::scenario("sar").walls.empty());
  REQUIRE(models_test::scenario("sar-obstacles").walls.size() == 4);
}

TEST_CASE("capacities allow distinct victim cells", "[models][scenario]") {
  const Scenario& s = models_test::scenario("sar");
  for (int i = 1; i < s.site_count(); ++i) {
    CAPTURE(i);
    REQUIRE(static_cast<int>(s.sites[static_cast<std::size_t>(i)].cells.size()) >= s.sites[static_cast<std::size_t>(i)].capacity);
    for (const Vec2& c : s.sites[static_cast<std::size_t>(i)].cells) REQUIRE(s.sites[static_cast<std::size_t>(i)].rect.contains_strictly(c));
  }
}

TEST_CASE("bad scenarios are rejected with the file, the field and what was expected", "[models][scenario]") {
  const json base = default_json();
  REQUIRE(error_of(base).empty());

  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    const char* expected_fragment;
  };
  const std::vector<Case> cases = {
      {"unknown top-level key", [](json& j) { j["colour"] = "red"; }, "test.json: colour: unknown key"},
      {"unknown nested key", [](json& j) { j["robot_types"]["ugv"]["wheels"] = 4; }, "test.json: robot_types.ugv.wheels: unknown key"},
      {"missing field", [](json& j) { j["victims"].erase("decay_rate"); }, "test.json: victims.decay_rate: missing required field"},
      {"wrong type", [](json& j) { j["episode"]["horizon"] = "long"; }, "test.json: episode.horizon: expected a number in (0, 1000000000], got \"long\""},
      {"out of range", [](json& j) { j["robot_types"]["ugv"]["max_speed"] = -1.0; }, "robot_types.ugv.max_speed: expected a number in (0"},
      {"probability > 1", [](json& j) { j["communication"]["success_probability"] = 1.5; }, "communication.success_probability"},
      {"site outside the world", [](json& j) { j["sites"][1]["rect"] = {16.5, 21.0, 6.5, 9.5}; }, "sites[1].rect: expected a rectangle inside the world"},
      {"degenerate rectangle", [](json& j) { j["sites"][2]["rect"] = {16, 15, 0.5, 3.5}; }, "sites[2].rect: expected a rectangle [x0, x1, y0, y1]"},
      {"overlapping sites", [](json& j) { j["sites"][3]["rect"] = {16.0, 18.0, 7.0, 9.0}; }, "sites[3].rect: expected a rectangle not overlapping site 1"},
      {"capacities below victims", [](json& j) { j["victims"]["count"] = 13; }, "victims.count: expected at most the total capacity of the sites (12)"},
      {"capacity above cells", [](json& j) { j["sites"][5]["capacity"] = 3; }, "sites[5].capacity: expected at most the 2 grid cells"},
      {"muster with capacity", [](json& j) { j["sites"][0]["capacity"] = 1; }, "sites[0].capacity"},
      {"unknown robot model", [](json& j) { j["robot_types"]["ugv"]["model"] = "tank"; }, "robot_types.ugv.model: expected a registered robot model"},
      {"unknown robot type", [](json& j) { j["robots"][0]["type"] = "boat"; }, "robots[0].type: expected the name of an entry of robot_types"},
      {"robot outside the world", [](json& j) { j["robots"][1]["start"] = {25.0, 5.0}; }, "robots[1].start: expected a point inside the world"},
      {"overlapping robots", [](json& j) { j["robots"][1]["start"] = {1.0, 4.2}; }, "robots[1].start: expected a point not overlapping ground robot 0"},
      {"comm pair with unknown type", [](json& j) { j["communication"]["ranges"][0]["between"] = {"ugv", "boat"}; }, "communication.ranges[0].between[1]"},
      {"wall over a site", [](json& j) { j["walls"] = json::array({json::array({10.0, 11.0, 8.0, 9.0})}); }, "walls[0]: expected a wall not overlapping site 3"},
      {"integer expected", [](json& j) { j["victims"]["count"] = 2.5; }, "victims.count: expected an integer"},
      {"unreachable site", [](json& j) { j["walls"] = json::array({json::array({15.0, 15.5, 0.0, 10.0})}); }, "sites[1]: expected a site reachable by every robot"},
      // The traits of both built-in types come from one reader (models/robot_traits.hpp).
      {"UAV without carrier keys", [](json& j) { j["robot_types"]["uav"]["pickup_duration"] = 1.0; }, "robot_types.uav.pickup_duration: unknown key"},
      {"UAV speed out of range", [](json& j) { j["robot_types"]["uav"]["max_speed"] = 2000.0; }, "robot_types.uav.max_speed: expected a number in (0, 1000]"},
      {"UGV pick-up time out of range", [](json& j) { j["robot_types"]["ugv"]["pickup_duration"] = -1.0; }, "robot_types.ugv.pickup_duration: expected a number in [0, 1000]"},
      {"UGV partial-load rule", [](json& j) { j["robot_types"]["ugv"]["expert_when_partly_loaded"] = "drop"; }, "robot_types.ugv.expert_when_partly_loaded"},
      {"first bad trait first", [](json& j) { j["robot_types"]["ugv"]["control_period"] = 0.0; j["robot_types"]["ugv"]["radius"] = 0.0; }, "robot_types.ugv.radius"},
      {"not JSON", nullptr, "test.json:1: not valid JSON"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    std::string message;
    if (c.edit) {
      json j = base;
      c.edit(j);
      message = error_of(j);
    } else {
      try {
        parse_scenario("{ not json", "test.json");
      } catch (const engine::InputError& e) {
        message = e.what();
      }
    }
    CAPTURE(message);
    REQUIRE(message.find(c.expected_fragment) != std::string::npos);
  }
}

TEST_CASE("a missing file is reported with its path", "[models][scenario]") {
  REQUIRE_THROWS_WITH(load_scenario("/nonexistent/scenario.json"), Catch::Contains("/nonexistent/scenario.json"));
}

TEST_CASE("the built-in robot models are registered", "[models][scenario]") {
  const auto models = RobotTypeRegistry::instance().models();
  REQUIRE(std::find(models.begin(), models.end(), "ugv") != models.end());
  REQUIRE(std::find(models.begin(), models.end(), "uav") != models.end());
}
