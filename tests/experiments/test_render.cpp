// `macdec render`: the SVG picture and the HTML replay of a real simulated episode, and the
// rejection of bad traces with the field named.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "experiments/render/html_replay.hpp"
#include "experiments/render/svg_render.hpp"
#include "experiments/render/trace_reader.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"
#include "models/trace.hpp"
#include "tests/capacity_fixture.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments::render;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kScenario = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
constexpr double kCritical = 0.3;  // configs/scenarios/sar.json victims.critical_health

// The default scenario with fast decay and a short horizon: a few seconds of simulation in
// which victims go through every health class.
json simulated_trace(std::uint64_t seed = 5) {
  std::ifstream in(kScenario);
  json s = json::parse(in);
  s["episode"]["horizon"] = 10.0;
  s["victims"]["decay_rate"] = 0.09;
  const models::Scenario scenario = models::parse_scenario(s.dump(), "sar-render-test");
  REQUIRE(scenario.victims.critical_health == kCritical);
  models::Simulator sim(scenario);
  const auto policy = models::builtin_policy_factory("expert", scenario, 0.85)();
  models::TraceRecorder recorder;
  models::RunOptions options;
  options.observer = &recorder;
  sim.run(seed, 0, *policy, options);
  return recorder.document();
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// Every start tag closed in order, one root element <svg>; returns "" or what is wrong.
std::string check_tags(const std::string& s) {
  std::vector<std::string> stack;
  std::size_t roots = 0;
  for (std::size_t p = s.find('<'); p != std::string::npos; p = s.find('<', p + 1)) {
    if (s.compare(p, 2, "<?") == 0 || s.compare(p, 4, "<!--") == 0) continue;
    const std::size_t end = s.find('>', p);
    if (end == std::string::npos) return "unterminated tag";
    const std::string tag = s.substr(p + 1, end - p - 1);
    if (tag.empty()) return "empty tag";
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "unbalanced </" + name + ">";
      stack.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
    if (stack.empty()) ++roots;
    if (stack.empty() && name != "svg") return "root element <" + name + ">";
    if (tag.back() != '/') stack.push_back(name);
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

// Health class of victim v at time t from the trace's raw JSON: the status of the last step
// at or before t, and health initial_health - decay_rate * t.
std::string expected_class(const json& doc, std::size_t v, double t) {
  std::size_t i = 0;
  for (std::size_t k = 0; k < doc["steps"].size(); ++k)
    if (doc["steps"][k]["t"].get<double>() <= t) i = k;
  const std::string status = doc["steps"][i]["victims"][v];
  if (status == "delivered") return "delivered";
  if (status == "dead") return "deceased";
  const json& victim = doc["victims"][v];
  const double h = victim["initial_health"].get<double>() - victim["decay_rate"].get<double>() * t;
  if (h <= 1e-9) return "deceased";  // at its death time (up to rounding) or later
  if (h < kCritical) return "critical";
  if (h < 0.6) return "medium";
  return "high";
}

const std::map<std::string, std::string> kColours = {{"high", "#2ca02c"},     {"medium", "#f2c618"},
                                                      {"critical", "#d62728"}, {"deceased", "#000000"},
                                                      {"delivered", "#2ca02c"}};

std::string error_of(const json& doc) {
  try {
    parse_trace(doc, "bad.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the SVG of a simulated episode has one marker per robot and victim, coloured by health", "[render]") {
  const json doc = simulated_trace();
  const Trace trace = parse_trace(doc, "simulated");
  REQUIRE(trace.robots.size() == 4);
  REQUIRE(trace.victims.size() == 6);
  REQUIRE(trace.end_time() > 0);
  CHECK(trace.critical_health == Approx(kCritical).margin(1e-9));

  std::set<std::string> classes_seen;
  const std::regex victim_re(
      "<circle class=\"victim\" data-victim=\"(\\d+)\" data-health-class=\"(\\w+)\"[^>]*? fill=\"(#[0-9a-f]{6})\"");
  for (const double t : {0.0, 0.05, 2.37, 5.0, 7.77, trace.end_time()}) {
    INFO("t = " << t);
    const std::string svg = render_svg(trace, t);
    CHECK(svg.rfind("<?xml", 0) == 0);
    CHECK(check_tags(svg) == "");
    CHECK(count(svg, "<svg") == 1);
    CHECK(count(svg, "</svg>") == 1);
    CHECK(count(svg, "<g class=\"robot\" ") == trace.robots.size());
    CHECK(count(svg, "<circle class=\"victim\" ") == trace.victims.size());
    CHECK(svg.find("t = ") != std::string::npos);
    CHECK(svg.find("id=\"legend\"") != std::string::npos);
    for (const auto& s : trace.sites) CHECK(svg.find(">" + s.name + "</text>") != std::string::npos);
    std::set<std::size_t> seen;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), victim_re); it != std::sregex_iterator(); ++it) {
      const std::size_t v = std::stoul((*it)[1]);
      const std::string cls = (*it)[2], fill = (*it)[3];
      INFO("victim " << v);
      CHECK(cls == expected_class(doc, v, t));
      CHECK(fill == kColours.at(cls));
      seen.insert(v);
      classes_seen.insert(cls);
    }
    CHECK(seen.size() == trace.victims.size());
  }
  // The fast decay makes the episode go through several classes.
  CHECK(classes_seen.size() >= 3);
}

TEST_CASE("frame_at interpolates poses between control steps and holds the discrete state", "[render]") {
  const Trace trace = parse_trace(simulated_trace(), "simulated");
  REQUIRE(trace.steps.size() > 3);
  const Step& a = trace.steps[2];
  const Step& b = trace.steps[3];
  const double t = 0.25 * a.t + 0.75 * b.t;
  const Frame f = frame_at(trace, t);
  CHECK(f.step == 2);
  for (std::size_t r = 0; r < trace.robots.size(); ++r) {
    CHECK(f.robots[r].x == Approx(0.25 * a.robots[r].x + 0.75 * b.robots[r].x));
    CHECK(f.robots[r].y == Approx(0.25 * a.robots[r].y + 0.75 * b.robots[r].y));
    CHECK(f.robots[r].macro_action == a.robots[r].macro_action);
  }
  CHECK(frame_at(trace, a.t).step == 2);
  CHECK_THROWS_AS(frame_at(trace, -0.1), std::invalid_argument);
  CHECK_THROWS_AS(frame_at(trace, trace.end_time() + 1), std::invalid_argument);
  CHECK_THROWS_WITH(render_svg(trace, 1e6), Catch::Contains("outside the episode"));
}

TEST_CASE("the HTML replay embeds the trace and has the controls", "[render]") {
  const json doc = simulated_trace();
  const Trace trace = parse_trace(doc, "simulated");
  const std::string html = render_html(trace);
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(count(html, "</html>") == 1);
  for (const char* control : {"id=\"play\"", "id=\"scrub\" type=\"range\"", "id=\"speed\"", "id=\"time\""})
    CHECK(html.find(control) != std::string::npos);
  // The embedded trace is the trace.
  const std::string open = "<script type=\"application/json\" id=\"trace-data\">";
  const std::size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const std::size_t b = html.find("</script>", a);
  REQUIRE(b != std::string::npos);
  const json embedded = json::parse(html.substr(a + open.size(), b - a - open.size()));
  CHECK(embedded == doc);
  CHECK(embedded["format"] == "macdec-sar-trace");
  // Self-contained: nothing fetched.
  CHECK(html.find("src=") == std::string::npos);
  CHECK(html.find("href=") == std::string::npos);
  CHECK(html.find("@import") == std::string::npos);
  CHECK(html.find("fetch(") == std::string::npos);
  CHECK(html.find("@@") == std::string::npos);
}

TEST_CASE("a capacity-2 robot's two victims are in the trace, on the robot in the SVG and the HTML", "[render][capacity]") {
  const models::Scenario scenario = capacity_fixture::capacity_scenario();
  models::Simulator sim(scenario);
  capacity_fixture::Scripted policy(scenario, capacity_fixture::kTwoVictims);
  models::TraceRecorder recorder;
  models::RunOptions options;
  options.observer = &recorder;
  sim.run(3, 0, policy, options);
  const json doc = recorder.document();
  // The trace: the heavy robot's `carrying` is a list, [], [a], then [a, b] (the episode ends
  // with the drop-off that delivers both: no victim is left).
  std::vector<std::size_t> sizes;
  double both_at = -1;
  for (const json& step : doc["steps"]) {
    const json& c = step["robots"][0]["carrying"];
    REQUIRE(c.is_array());
    if (sizes.empty() || sizes.back() != c.size()) sizes.push_back(c.size());
    if (c.size() == 2 && both_at < 0) both_at = step["t"].get<double>() + 0.05;
  }
  CHECK(sizes == std::vector<std::size_t>{0, 1, 2});
  REQUIRE(both_at > 0);

  const Trace trace = parse_trace(doc, "capacity");
  const Frame f = frame_at(trace, both_at);
  REQUIRE(f.robots[0].carried.size() == 2);
  const int a = f.robots[0].carried[0], b = f.robots[0].carried[1];
  // Both with the robot, side by side (0.3 m apart), none left at its site.
  for (const int v : {a, b}) {
    CHECK(f.victims[static_cast<std::size_t>(v)].carrier == 0);
    CHECK(f.victims[static_cast<std::size_t>(v)].status == VictimStatus::carried);
    CHECK(f.victims[static_cast<std::size_t>(v)].y == Approx(f.robots[0].y));
  }
  CHECK(f.victims[static_cast<std::size_t>(a)].x == Approx(f.robots[0].x - 0.15));
  CHECK(f.victims[static_cast<std::size_t>(b)].x == Approx(f.robots[0].x + 0.15));

  const std::string svg = render_svg(trace, both_at);
  CHECK(check_tags(svg) == "");
  CHECK(svg.find("data-carrying=\"" + std::to_string(a) + "\" data-carried=\"2\"") != std::string::npos);
  const std::string label = "[v" + std::to_string(a) + ", v" + std::to_string(b) + "]";
  CHECK(svg.find(label + "</text>") != std::string::npos);
  CHECK(svg.find("carrying v" + std::to_string(a) + ", v" + std::to_string(b)) != std::string::npos);
  // Both drawn in the carried layer, none among the waiting victims.
  const std::size_t carried = svg.find("<g id=\"carried\">"), labels = svg.find("<g id=\"robot-labels\">");
  REQUIRE(carried != std::string::npos);
  REQUIRE(labels != std::string::npos);
  const std::string layer = svg.substr(carried, labels - carried);
  CHECK(count(layer, "<circle class=\"victim\" ") == 2);
  CHECK(count(layer, "data-status=\"carried\"") == 2);

  // The legend: every type by name, each with a marker of its own colour.
  std::set<std::string> fills;
  for (const std::string type : {"heavy", "ugv", "uav"}) {
    const std::string tag = std::string("<g class=\"legend-type\" data-type=\"").append(type).append("\"");
    const std::size_t at = svg.find(tag);
    REQUIRE(at != std::string::npos);
    const std::size_t fill = svg.find("fill=\"#", at);
    fills.insert(svg.substr(fill + 6, 7));
    CHECK(svg.find(std::string(">").append(type).append(" ("), at) != std::string::npos);
  }
  CHECK(fills.size() == 3);
  CHECK(svg.find(">heavy (ground, arrow = heading, carries 2)</text>") != std::string::npos);
  CHECK(svg.find(">uav (aerial, quadrotor)</text>") != std::string::npos);

  // The HTML replay: the same legend, and the types' colours for its markers.
  const std::string html = render_html(trace);
  CHECK(html.find("<g class=\"legend-type\" data-type=\"heavy\"") != std::string::npos);
  CHECK(html.find("\"type_styles\":[") != std::string::npos);
}

TEST_CASE("bad traces are rejected with the field named", "[render]") {
  const json good = simulated_trace();
  REQUIRE(error_of(good) == "");
  {
    json d = good;
    d.erase("steps");
    CHECK_THAT(error_of(d), Catch::Equals("bad.json: steps: missing required field"));
  }
  {
    json d = good;
    d["steps"][1]["robots"][0]["x"] = "left";
    CHECK_THAT(error_of(d), Catch::Equals("bad.json: steps[1].robots[0].x: expected a number in [-inf, inf], got \"left\""));
  }
  {
    json d = good;
    d["victims"][2].erase("initial_health");
    CHECK_THAT(error_of(d), Catch::Equals("bad.json: victims[2].initial_health: missing required field"));
  }
  {
    json d = good;
    d["steps"][3]["victims"][1] = "asleep";
    CHECK_THAT(error_of(d), Catch::StartsWith("bad.json: steps[3].victims[1]: expected one of \"waiting\""));
  }
  {
    json d = good;
    d["steps"][2]["robots"].erase(1);
    CHECK_THAT(error_of(d), Catch::Equals("bad.json: steps[2].robots: expected an array of 4 items, got 3 items"));
  }
  {
    json d = good;
    d["format"] = "something-else";
    CHECK_THAT(error_of(d), Catch::Equals("bad.json: format: expected one of \"macdec-sar-trace\", got \"something-else\""));
  }
  {
    json d = good;
    d["world"]["bounds"] = json::array({0, 20, 0});
    CHECK_THAT(error_of(d), Catch::StartsWith("bad.json: world.bounds: expected a rectangle"));
  }
  {
    json d = good;
    d["steps"][1]["robots"][0]["carrying"] = 17;
    CHECK_THAT(error_of(d), Catch::StartsWith("bad.json: steps[1].robots[0].carrying: expected an integer in [-1, "));
  }
  {
    json d = good;
    d["summary"]["bonus"] = 1;
    CHECK_THAT(error_of(d), Catch::StartsWith("bad.json: summary.bonus: unknown key"));
  }
  CHECK_THAT(error_of(json::array()), Catch::Equals("bad.json: (top level): expected an object, got []"));
  // Files: missing, not JSON; every message is one line.
  const auto dir = test_support::fresh_temp_dir("render");
  CHECK_THROWS_WITH(read_trace_file((dir / "none.json").string()), Catch::Contains((dir / "none.json").string() + ": cannot open file"));
  std::ofstream(dir / "broken.json") << "{\"format\": \"macdec-sar-trace\", ";
  try {
    read_trace_file((dir / "broken.json").string());
    FAIL("accepted broken JSON");
  } catch (const engine::InputError& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("not valid JSON"));
    CHECK(m.find('\n') == std::string::npos);
  }
  fs::remove_all(dir);
}

