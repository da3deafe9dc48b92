// Issue 11, one strict reader: for every reader of an input file (scenario, a robot type's
// parameters, sweep config, Dec-POMDP sweep config, dataset, controller, trace, record,
// references.json), a wrong type, a missing field, an unknown key and an out-of-range value
// each give an engine::InputError naming the file, the line where one is known, and the JSON
// path (docs/input.md).
#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "engine/random_stream.hpp"
#include "experiments/dpomdp/dpomdp_sweep.hpp"
#include "experiments/render/trace_reader.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "models/scenario.hpp"
#include "safety_helpers.hpp"

using namespace safety;
using nlohmann::json;

namespace {

struct Case {
  const char* what;
  std::function<void(json&)> edit;
  std::string path;      // the JSON path the message must name
  std::string fragment;  // what it must say about it
};

// Reads `doc` with `read`, which must throw an InputError.
engine::InputError error_of(const std::function<void(const json&)>& read, const json& doc) {
  try {
    read(doc);
  } catch (const engine::InputError& e) {
    return e;
  }
  FAIL("accepted");
  throw std::logic_error("unreachable");
}

// Every case of `cases` is refused by `read` with `file` (and `line` when not 0), the path and
// the fragment, in the form "file[:line]: path: fragment".
void check_reader(const std::function<void(const json&)>& read, const json& good, const std::string& file,
                  std::size_t line, const std::vector<Case>& cases) {
  REQUIRE_NOTHROW(read(good));
  for (const Case& c : cases) {
    CAPTURE(c.what);
    json doc = good;
    c.edit(doc);
    const engine::InputError e = error_of(read, doc);
    CAPTURE(e.what());
    CHECK(e.file() == file);
    CHECK(e.path() == c.path);
    CHECK(e.line() == line);
    std::string where = file;  // built step by step (GCC 12 warns falsely, -Wrestrict, on ":" + std::string)
    if (line > 0) where.append(":").append(std::to_string(line));
    where.append(": ").append(c.path).append(": ");
    CHECK_THAT(e.what(), Catch::StartsWith(where + c.fragment));
  }
}

// Four cases: a wrong type, a missing field, an unknown key, an out-of-range value.
std::vector<Case> four(const std::string& prefix, const char* wrong_type_key, json wrong_value, const std::string& wrong,
                       const char* required_key, const char* range_key, json range_value, const std::string& range) {
  auto at = [prefix](json& j) -> json& { return prefix.empty() ? j : j[json::json_pointer(prefix)]; };
  // "/agents/1" -> "agents[1].", the reader's spelling of the path.
  std::string p;
  for (std::size_t i = 1, next = 0; i <= prefix.size(); i = next + 1) {
    next = std::min(prefix.find('/', i), prefix.size());
    const std::string segment = prefix.substr(i, next - i);
    const bool index = !segment.empty() && segment.find_first_not_of("0123456789") == std::string::npos;
    if (index)
      p.append("[").append(segment).append("]");
    else
      p.append(p.empty() ? "" : ".").append(segment);
  }
  if (!p.empty()) p += ".";
  return {
      {"wrong type", [=](json& j) { at(j)[wrong_type_key] = wrong_value; }, p + wrong_type_key, wrong},
      {"missing field", [=](json& j) { at(j).erase(required_key); }, p + required_key, "missing required field"},
      {"unknown key", [=](json& j) { at(j)["colour"] = "red"; }, p + "colour", "unknown key"},
      {"out of range", [=](json& j) { at(j)[range_key] = range_value; }, p + range_key, range},
  };
}

}  // namespace

TEST_CASE("scenario: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  auto read = [](const json& j) { models::parse_scenario(j.dump(2), "s.json"); };
  check_reader(read, sar_json(), "s.json", 0,
               four("/episode", "horizon", "long", "expected a number in (0, 1000000000], got \"long\"", "discount",
                    "discount", 1.5, "expected a number in (0, 1], got 1.5"));
  check_reader(read, sar_json(), "s.json", 0,
               four("/communication", "success_probability", "high", "expected a number in [0, 1], got \"high\"",
                    "period", "success_probability", 1.5, "expected a number in [0, 1], got 1.5"));
}

TEST_CASE("a robot type's parameters: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  auto read = [](const json& j) { models::parse_scenario(j.dump(2), "s.json"); };
  check_reader(read, sar_json(), "s.json", 0,
               four("/robot_types/ugv", "max_speed", "fast", "expected a number in (0, 1000], got \"fast\"", "radius",
                    "max_speed", -1, "expected a number in (0, 1000], got -1"));
}

TEST_CASE("sweep config: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  auto read = [](const json& j) { experiments::parse_sweep_config(j, "cfg.json"); };
  const json good = tiny_sweep(scratch("input_sweep"));
  check_reader(read, good, "cfg.json", 0,
               four("", "repetitions", "3", "expected an integer in [1, 10000], got \"3\"", "seed", "repetitions", 0,
                    "expected an integer in [1, 10000], got 0"));
  check_reader(read, good, "cfg.json", 0,
               {{"wrong type", [](json& j) { j["grid"]["K"] = "ten"; }, "grid.K", "expected a non-empty array, got \"ten\""},
                {"missing field", [](json& j) { j["grid"].erase("M"); }, "grid.M", "missing required field"},
                {"unknown key", [](json& j) { j["isem"]["colour"] = 1; }, "isem.colour", "unknown key"},
                {"out of range", [](json& j) { j["grid"]["Q"] = {100}; }, "grid.Q[0]", "expected an integer in [1, 64], got 100"},
                {"enumeration", [](json& j) { j["poem"]["weights"] = "heavy"; }, "poem.weights",
                 "expected one of \"paper\", \"clipped\", \"none\", got \"heavy\""}});
}

TEST_CASE("Dec-POMDP sweep config: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  const fs::path file = scratch("input_dpomdp") / "d.json";
  auto read = [&](const json& j) {
    write(file, j.dump(2));
    experiments::dpomdp::load_sweep_config(file.string());
  };
  json good = json::parse(slurp(std::string(MACDEC_SOURCE_DIR) + "/configs/dpomdp.json"));
  // Copied out of the repository: its problem files by absolute path (they are found relative
  // to the config file, never to the working folder).
  for (json& p : good["problems"]) p["file"] = std::string(MACDEC_SOURCE_DIR) + "/" + p["file"].get<std::string>();
  check_reader(read, good, file.string(), 0,
               four("", "seed", -4, "expected a non-negative integer, got -4", "seed", "repetitions", 1,
                    "expected an integer in [2, 1000], got 1"));
}

TEST_CASE("dataset: wrong type, missing field, unknown key, out of range, with the line", "[safety][input]") {
  const std::string text = slurp(small_dataset());
  const std::size_t end = text.find('\n');
  const json header = json::parse(text.substr(0, end));
  const std::string rest = text.substr(end + 1);
  const std::size_t end2 = rest.find('\n');
  const json episode = json::parse(rest.substr(0, end2));
  const fs::path file = scratch("input_dataset") / "d.jsonl";
  // Line 1: the header; line 2: the first episode.
  auto read_header = [&](const json& h) {
    write(file, h.dump() + "\n" + rest);
    learning::load_dataset(file);
  };
  auto read_episode = [&](const json& e) {
    write(file, header.dump() + "\n" + e.dump() + "\n" + rest.substr(end2 + 1));
    learning::load_dataset(file);
  };
  check_reader(read_header, header, file.string(), 1,
               four("/behaviour", "rho", "half", "expected a number in [0, 1], got \"half\"", "policy", "rho", 1.5,
                    "expected a number in [0, 1], got 1.5"));
  check_reader(read_episode, episode, file.string(), 2,
               {{"wrong type", [](json& j) { j["decisions"][0][0] = "t"; }, "decisions[0][0]", "expected a number"},
                {"missing field", [](json& j) { j.erase("rewards"); }, "rewards", "missing required field"},
                {"unknown key", [](json& j) { j["colour"] = 1; }, "colour", "unknown key"},
                {"out of range", [](json& j) { j["decisions"][0][1] = 99; }, "decisions[0][1]",
                 "expected an integer in [0, 3], got 99"}});
}

TEST_CASE("controller: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  engine::RandomStream stream(4, {});
  const std::vector<learning::ControllerShape> shapes{{2, 3, 2}, {1, 3, 2}};
  const json good = json::parse(learning::controller_to_json(learning::sample_joint_controller(shapes, stream)));
  auto read = [](const json& j) { learning::controller_from_json(j.dump(), "c.json"); };
  check_reader(read, good, "c.json", 0,
               four("/agents/1", "mu", "x", "expected an array of 1 items, got \"x\"", "delta", "nodes", 0,
                    "expected an integer in [1, 1000000], got 0"));
}

TEST_CASE("trace: wrong type, missing field, unknown key, out of range", "[safety][input]") {
  const fs::path dir = scratch("input_trace");
  REQUIRE(macdec({"simulate", "--episodes", "1", "--policy", "expert", "--trace", (dir / "t.json").string()}).code == 0);
  const json good = json::parse(slurp(dir / "t.json"));
  auto read = [](const json& j) { experiments::render::parse_trace(j, "t.json"); };
  check_reader(read, good, "t.json", 0,
               four("/summary", "saved", "two", "expected an integer in [0, 1073741824], got \"two\"", "lost", "alive",
                    -1, "expected an integer in [0, 1073741824], got -1"));
  check_reader(read, good, "t.json", 0,
               four("", "discount", "high", "expected a number in [0, 1], got \"high\"", "events", "discount", 2,
                    "expected a number in [0, 1], got 2"));
}

TEST_CASE("record: wrong type, missing field, unknown key, out of range, with the line", "[safety][input]") {
  experiments::CellRecord r;
  r.key = {experiments::algorithm_named("poem"), 0.5, 10, 1, 1, 0};
  r.metrics.estimates["wis"] = {0.5, -0.7, 1, 3.0, 0.2};
  const json good = experiments::to_json(r);
  const engine::JsonSource source{"records.jsonl", 3};
  auto read = [&](const json& j) { experiments::record_from_json(j, source); };
  check_reader(read, good, "records.jsonl", 3,
               four("", "test_value", "x", "expected a number in [-inf, inf], got \"x\"", "poem_runs", "K", 10.5,
                    "expected an integer in [0, 1000000000], got 10.5"));
  check_reader(read, good, "records.jsonl", 3,
               four("/estimates/wis", "ess", nullptr, "expected a number in [-inf, inf], got null", "max_share", "sign",
                    2, "expected an integer in [-1, 1], got 2"));
}

TEST_CASE("references.json: wrong type, missing field, unknown key, out of range, with the entry's line",
          "[safety][input]") {
  const json stat = {{"mean", 1.0}, {"sd", 0.5}, {"se", 0.1}, {"n", 4}};
  const json row = {{"policy", "behaviour"}, {"rho", 0.5}, {"onpolicy_value", stat}, {"victims_saved", stat},
                    {"victims_lost", stat}};
  json expert = row;
  expert["policy"] = "expert";
  const json good = json::array({expert, row});
  const fs::path file = scratch("input_references") / "references.json";
  auto read = [&](const json& j) {
    write(file, j.dump(2));
    experiments::read_references_file(file.string());
  };
  // The line where the second entry starts.
  const std::string text = good.dump(2);
  const std::size_t second = text.find("\n  {", text.find("\n  {") + 1);
  const auto line = static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(second), '\n')) + 2;
  REQUIRE_NOTHROW(read(good));
  CHECK(experiments::read_references_file(file.string()).size() == 2);
  check_reader(read, good, file.string(), line,
               four("/1", "rho", "x", "expected a number in [0, 1], got \"x\"", "victims_lost", "rho", 2,
                    "expected a number in [0, 1], got 2"));
  check_reader(read, good, file.string(), line,
               four("/1/victims_saved", "mean", "x", "expected a number in [-inf, inf], got \"x\"", "n", "n", -1,
                    "expected an integer in [0, 2147483647], got -1"));
}
