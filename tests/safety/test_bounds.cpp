// Class 3: every number that sizes memory, threads or loops has a limit that fits the machine.
#include <algorithm>
#include <chrono>
#include <functional>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/memory_estimate.hpp"
#include "models/scenario.hpp"
#include "safety_helpers.hpp"

using namespace safety;
using nlohmann::json;

namespace {

std::string scenario_error(const json& j) {
  try {
    models::parse_scenario(j.dump(2), "hostile.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "accepted";
}

std::string dataset_error(const std::string& text) {
  const fs::path p = scratch("dataset_error") / "d.jsonl";
  write(p, text);
  try {
    learning::load_dataset(p);
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "accepted";
}

// The small dataset with one decision or reward value replaced.
std::string small_dataset_with(const std::function<void(json&)>& change) {
  std::istringstream in(slurp(small_dataset()));
  std::string line, out;
  int n = 0;
  while (std::getline(in, line)) {
    if (n++ == 1) {
      json e = json::parse(line);
      change(e);
      line = e.dump();
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("option --threads -1 is an error naming --threads in every command", "[safety][bounds][cli]") {
  const fs::path dir = scratch("threads_negative");
  for (std::vector<std::string> args :
       {std::vector<std::string>{"simulate", "-n", "1"}, {"collect", "-K", "1", "--out", (dir / "d.jsonl").string()},
        {"learn", "--train", small_dataset().string(), "--out", (dir / "c.json").string()},
        {"evaluate", "--controller", "x.json", "--scenario", "sar"}, {"sweep", "configs/quick.json"}}) {
    args.push_back("--threads");
    args.push_back("-1");
    const Run r = macdec(args);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains("--threads"));
    CHECK_THAT(r.err, !Catch::Contains("4294967295"));
  }
}

TEST_CASE("option --threads above the cap is an error", "[safety][bounds][cli]") {
  const Run r = macdec({"simulate", "-n", "1", "--threads", "100000"});
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("--threads must be in [1, 1024]"));
  CHECK_THROWS_AS(engine::ThreadPool(5000), std::invalid_argument);
}

TEST_CASE("a thread that cannot be started is reported, and nothing deadlocks", "[safety][bounds]") {
  engine::ThreadPool::set_start_limit_for_testing(2);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(engine::ThreadPool(8), Catch::Contains("cannot start thread 3 of 8"));
  engine::ThreadPool::set_start_limit_for_testing(-1);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
  engine::ThreadPool pool(3);
  std::atomic<int> sum{0};
  pool.parallel_for(10, [&](std::size_t i) { sum += static_cast<int>(i); });
  CHECK(sum == 45);
}

TEST_CASE("negative values of unsigned options are errors naming the option", "[safety][bounds][cli]") {
  const fs::path dir = scratch("negative_options");
  const std::string out = (dir / "d.jsonl").string();
  struct Case {
    std::vector<std::string> args;
    const char* option;
  };
  for (const Case& c : {Case{{"collect", "-K", "-5", "--out", out}, "--episodes"},
                        Case{{"collect", "-K", "1", "--seed=-1", "--out", out}, "--seed"},
                        Case{{"collect", "-K", "1", "--seed", "-1", "--out", out}, "seed"},
                        Case{{"evaluate", "--controller", "c.json", "--scenario", "sar", "--onpolicy-episodes=-1"},
                             "--onpolicy-episodes"},
                        Case{{"simulate", "--first=-3"}, "--first"}}) {
    const Run r = macdec(c.args);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.option));
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("option --first-episode 2^64-1 is an error naming the option", "[safety][bounds][cli]") {
  const fs::path dir = scratch("first_episode");
  const Run r = macdec({"collect", "-K", "2", "--first-episode", "18446744073709551615", "--out", (dir / "d.jsonl").string()});
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("--first-episode"));
  CHECK_FALSE(fs::exists(dir / "d.jsonl"));
}

TEST_CASE("world bounds of 1e9 are refused up front with the cell count, naming cell_size", "[safety][bounds]") {
  json s = sar_json();
  s["world"]["bounds"] = {0, 1e9, 0, 1e9};
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = scenario_error(s);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2));
  CHECK_THAT(e, Catch::Contains("world.cell_size"));
  CHECK_THAT(e, Catch::Contains("grid cells"));
}

TEST_CASE("world bounds of 3e9 do not overflow into 0 grid cells", "[safety][bounds]") {
  json s = sar_json();
  s["world"]["bounds"] = {0, 3e9, 0, 3e9};
  const std::string e = scenario_error(s);
  CHECK_THAT(e, Catch::Contains("world.cell_size"));
  CHECK_THAT(e, !Catch::Contains("0 grid cells strictly"));
}

TEST_CASE("a primitive_step so small that an episode needs too many steps is refused", "[safety][bounds]") {
  json s = sar_json();
  s["macro_actions"]["primitive_step"] = 1e-9;
  const std::string e = scenario_error(s);
  CHECK_THAT(e, Catch::Contains("primitive_step"));
  CHECK_THAT(e, Catch::Contains("primitive steps per episode"));
}

TEST_CASE("too many walls are refused, naming walls", "[safety][bounds]") {
  json s = sar_json();
  s["walls"] = json::array();
  for (int i = 0; i < 201; ++i) s["walls"].push_back({1.0, 1.01, 1.0, 1.01});
  CHECK_THAT(scenario_error(s), Catch::Contains("walls"));
}

TEST_CASE("a dataset header claiming 1e8 observations is refused with the memory it needs", "[safety][bounds]") {
  std::string text = slurp(small_dataset());
  const auto at = text.find("\"observations\":648");
  REQUIRE(at != std::string::npos);
  text.replace(at, 18, "\"observations\":100000000");
  const std::string e = dataset_error(text);
  CHECK_THAT(e, Catch::Contains(":1: agents[0]"));
  CHECK_THAT(e, Catch::Contains("GB"));
}

TEST_CASE("option --Q values that cannot be allocated are refused up front with an estimate", "[safety][bounds][cli]") {
  const fs::path dir = scratch("big_q");
  const Run r = macdec({"learn", "--algo", "poem", "--Q", "1000", "--train", small_dataset().string(), "--out",
                        (dir / "c.json").string()});
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("--Q 1000"));
  CHECK_THAT(r.err, Catch::Contains("needs about"));
  std::vector<learning::AgentSpec> agents{{"a", 1'000'000, 5}};
  CHECK_THROWS_WITH(learning::check_learning_memory(agents, 1000, 1, 8, "--Q"), Catch::Contains("TB"));
  CHECK_NOTHROW(learning::check_learning_memory(agents, 1, 1, 8, "--Q"));
}

TEST_CASE("a sweep grid.Q x grid.M that cannot be allocated is refused naming grid.M", "[safety][bounds]") {
  json c = tiny_sweep(scratch("sweep_big_q") / "out");
  c["grid"]["Q"] = {64};
  c["grid"]["M"] = {64};
  c["algorithms"] = {"isem"};
  const auto config = experiments::parse_sweep_config(c, "big.json");
  const models::Scenario scenario = models::load_scenario(sar());
  // 3 UGVs and a UAV, 648 observations: the estimate against this machine's memory.
  const std::vector<learning::AgentSpec> agents{{"ugv", 648, 7}, {"ugv", 648, 7}, {"ugv", 648, 7}, {"uav", 648, 6}};
  if (learning::learning_bytes(agents, 64, 64, 8) > learning::physical_memory_bytes())
    // One slot of 64 nodes fits: the 64 slots (grid.M) are what is too many (issue 21).
    CHECK_THROWS_WITH(experiments::check_sweep_memory(config, scenario),
                      Catch::Contains("big.json: grid.M 64 (with grid.Q 64): learning 64 slot(s)"));
  c["grid"]["Q"] = {2};
  CHECK_NOTHROW(experiments::check_sweep_memory(experiments::parse_sweep_config(c, "small.json"), scenario));
}

TEST_CASE("1e400 in a scenario names the file, line and field", "[safety][bounds]") {
  std::string text = sar_json().dump(2);
  const auto at = text.find("\"decay_rate\": ");
  REQUIRE(at != std::string::npos);
  const auto end = text.find_first_of(",\n}", at + 14);
  text.replace(at + 14, end - at - 14, "1e400");
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const fs::path p = scratch("overflow_scenario") / "s.json";
  write(p, text);
  try {
    models::load_scenario(p.string());
    FAIL("accepted");
  } catch (const engine::InputError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith(p.string() + ":" + std::to_string(line) + ": victims.decay_rate: not valid JSON"));
    CHECK(e.line() == line);
    CHECK_THAT(e.what(), Catch::Contains("1e400"));
  }
}

TEST_CASE("1e400 in a sweep config, a controller and a dataset gives file, line and field", "[safety][bounds]") {
  const fs::path dir = scratch("overflow_files");
  write(dir / "c.json", "{\n  \"name\": \"x\",\n  \"seed\": 1e400\n}\n");
  CHECK_THROWS_WITH(engine::read_json_file((dir / "c.json").string()),
                    Catch::StartsWith((dir / "c.json").string() + ":3: seed: not valid JSON"));
  CHECK_THROWS_WITH(learning::controller_from_json("{\"format\": \"macdec-controller\",\n \"agents\": [{\"mu\": [1e400]}]}", "ctl.json"),
                    Catch::StartsWith("ctl.json:2: agents[0].mu[0]: not valid JSON"));
  const std::string e = small_dataset_with([](json& ep) { ep["rewards"] = json::array(); });
  std::string text = e;
  const auto at = text.find("\"rewards\":[]");
  REQUIRE(at != std::string::npos);
  text.replace(at, 12, "\"rewards\":[[1,1e400]]");
  CHECK_THAT(dataset_error(text), Catch::Contains("d.jsonl:2: rewards[0][1]: not valid JSON"));
}

TEST_CASE("a directory where a file is expected says 'is a directory'", "[safety][bounds]") {
  const fs::path dir = scratch("dir_as_file");
  CHECK_THROWS_WITH(models::load_scenario(dir.string()), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(engine::read_json_file(dir.string()), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(learning::load_controller(dir), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(learning::load_dataset(dir), Catch::Contains("is a directory"));
  const Run r = macdec({"render", "--trace", dir.string(), "--html", (dir / "x.html").string()});
  CHECK_THAT(r.err, Catch::Contains("is a directory"));
}

TEST_CASE("a behaviour probability of 1e-320 is refused with its line", "[safety][bounds]") {
  const std::string text = small_dataset_with([](json& ep) { ep["decisions"][0][4] = 1e-320; });
  const std::string e = dataset_error(text);
  CHECK_THAT(e, Catch::Contains("d.jsonl:2: decisions[0][4]: behaviour probability"));
  CHECK_THAT(e, Catch::Contains("importance weight"));
}

TEST_CASE("rewards summing past 1e308 are refused with their line", "[safety][bounds]") {
  const std::string text = small_dataset_with([](json& ep) {
    ep["rewards"] = json::array({json::array({0.0, 1.5e308}), json::array({1.0, 1.5e308})});
  });
  const std::string e = dataset_error(text);
  CHECK_THAT(e, Catch::Contains("d.jsonl:2: rewards[1][1]: the rewards of the episode sum past the largest double"));
}

TEST_CASE("controller probabilities off by 1e-7 are reported with enough digits", "[safety][bounds]") {
  const fs::path dir = scratch("ctl_digits");
  REQUIRE(macdec({"learn", "--algo", "poem", "--max-iter", "2", "--train", small_dataset().string(), "--out",
                  (dir / "c.json").string()}).code == 0);
  json c = json::parse(slurp(dir / "c.json"));
  c["agents"][0]["mu"] = {1.0000001};
  CHECK_THROWS_WITH(learning::controller_from_json(c.dump(), "c.json"), Catch::Contains("1.0000001"));
  c["agents"][0]["mu"] = {0.9999};
  CHECK_THROWS_WITH(learning::controller_from_json(c.dump(), "c.json"), Catch::Contains("0.9999"));
}

TEST_CASE("JSON errors name the field inside arrays of objects", "[safety][bounds]") {
  try {
    engine::parse_json_text("{\"a\": [{\"x\": 1}, {\"x\": 2}, {\"y\": [0, 1,\n 1e999]}]}", "f.json");
    FAIL("accepted");
  } catch (const engine::InputError& e) {
    CHECK(e.path() == "a[2].y[2]");
    CHECK(e.line() == 2);
    CHECK_THAT(e.what(), Catch::StartsWith("f.json:2: a[2].y[2]: not valid JSON"));
    CHECK_THAT(e.what(), Catch::Contains("1e999"));
  }
  CHECK_THROWS_WITH(engine::parse_json_text("{\"k\": tru}", "f.json"), Catch::StartsWith("f.json:1: k: not valid JSON"));
  CHECK(engine::parse_json_text("[1, 2]", "f.json").size() == 2);
}
