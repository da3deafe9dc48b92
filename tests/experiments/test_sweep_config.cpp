#include <string>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "experiments/sweep/sweep_config.hpp"

using nlohmann::json;

namespace {

json minimal() {
  return json::parse(R"({
    "name": "tiny", "scenario": "configs/scenarios/sar.json",
    "grid": {"rho": [0.85], "K": [20, 40], "M": [1, 2], "Q": [1]},
    "algorithms": ["poem", "isem"], "repetitions": 3, "seed": 7
  })");
}

// The error message of parsing `j`, which must fail.
std::string error_of(const json& j) {
  try {
    experiments::parse_sweep_config(j, "cfg.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  FAIL("config was accepted");
  return "";
}

}  // namespace

TEST_CASE("a valid sweep config parses with the spec's defaults", "[sweep_config]") {
  const auto c = experiments::parse_sweep_config(minimal(), "cfg.json");
  CHECK(c.output_dir == "results/tiny");
  CHECK(c.isem().poem.tolerance == 1e-6);
  CHECK(c.isem().poem.max_iterations == 300);
  CHECK(c.isem().epsilon == 0.05);
  CHECK(c.isem().t_max == 10);
  CHECK(c.evaluation.test_episodes == 1000);
  CHECK(c.eval_episodes(20) == 25);    // at least 25
  CHECK(c.eval_episodes(1000) == 250);  // K / 4
  // PoEM cells do not vary M: per repetition 2 K values x (1 PoEM + 2 iSEM).
  const auto cells = experiments::enumerate_cells(c);
  CHECK(cells.size() == 3u * 2u * 3u);
  for (const auto& k : cells)
    if (k.algorithm == experiments::algorithm_named("poem")) CHECK(k.M == 1);
}

TEST_CASE("bad sweep configs are refused with the key named", "[sweep_config]") {
  {
    auto j = minimal();
    j["grdi"] = 1;
    CHECK_THAT(error_of(j), Catch::Contains("cfg.json: grdi: unknown key"));
  }
  {
    auto j = minimal();
    j["grid"]["rho"] = json::array();
    CHECK_THAT(error_of(j), Catch::Contains("cfg.json: grid.rho: expected a non-empty array, got 0 items"));
  }
  {
    auto j = minimal();
    j["grid"]["rho"] = {0.5, 1.5};
    CHECK_THAT(error_of(j), Catch::Contains("grid.rho[1]: expected a number in [0, 1]"));
  }
  {
    auto j = minimal();
    j["grid"]["K"] = {20, "forty"};
    CHECK_THAT(error_of(j), Catch::Contains("grid.K[1]: expected an integer"));
  }
  {
    auto j = minimal();
    j["grid"]["Q"] = {0};
    CHECK_THAT(error_of(j), Catch::Contains("grid.Q[0]: expected an integer in [1, 64]"));
  }
  {
    auto j = minimal();
    j["repetitions"] = 0;
    CHECK_THAT(error_of(j), Catch::Contains("repetitions: expected an integer in [1,"));
  }
  {
    auto j = minimal();
    j["algorithms"] = {"poem", "sgd"};
    CHECK_THAT(error_of(j), Catch::Contains("algorithms[1]: expected one of"));
  }
  {
    auto j = minimal();
    j.erase("seed");
    CHECK_THAT(error_of(j), Catch::Contains("cfg.json: seed: missing required field"));
  }
  {
    auto j = minimal();
    j["poem"] = {{"tolerance", 0.0}};
    CHECK_THAT(error_of(j), Catch::Contains("poem.tolerance: expected a positive number"));
  }
  {
    auto j = minimal();
    j["isem"] = {{"t_max", 2.5}};
    CHECK_THAT(error_of(j), Catch::Contains("isem.t_max: expected an integer"));
  }
  {
    auto j = minimal();
    j["name"] = "../escape";
    CHECK_THAT(error_of(j), Catch::Contains("name: expected letters"));
  }
  {
    auto j = minimal();
    j["grid"]["K"] = {20, 20};
    CHECK_THAT(error_of(j), Catch::Contains("grid.K: expected distinct values"));
  }
  {
    auto j = minimal();
    j["algorithms"] = {"poem"};
    j["figures"] = json::parse(R"([{"name": "m", "x": "M"}])");
    CHECK_THAT(error_of(j), Catch::Contains("figures[0].x"));
  }
  {
    auto j = minimal();
    j["figures"] = json::parse(R"([{"name": "k", "x": "K", "where": {"Q": 3}}])");
    CHECK_THAT(error_of(j), Catch::Contains("figures[0].where.Q: expected a value of grid.Q"));
  }
  CHECK_THROWS_WITH(experiments::load_sweep_config("/nonexistent/sweep.json"),
                    Catch::Contains("/nonexistent/sweep.json: cannot open file"));
}

TEST_CASE("sweep configs name iSEM's selection, the baseline, the restriction and PoEM's variants", "[sweep_config]") {
  auto j = minimal();
  j["algorithms"] = json::array({"poem", "isem", "isem-rollouts", "frequency"});
  j["grid"]["Q"] = json::array({1, 3});
  j["isem"] = {{"select", "wpdis"}, {"epsilon_mode", "relative"}, {"rollout_episodes", 50}};
  j["poem"] = {{"weights", "clipped"}, {"weight_clip", 100.0}, {"temper", 0.5}, {"temper_schedule", "geometric"},
               {"temper_iterations", 10}, {"prior", 0.1}};
  j["restrict_to_initiation_sets"] = false;
  const auto c = experiments::parse_sweep_config(j, "cfg.json");
  REQUIRE(c.algorithms.size() == 4);
  CHECK(c.algorithms[1] == experiments::algorithm_named("isem-wpdis"));  // plain "isem" selects by isem.select
  CHECK(c.algorithms[2] == experiments::algorithm_named("isem-rollouts"));
  CHECK(std::string(experiments::algorithm_name(c.algorithms[1])) == "isem-wpdis");
  CHECK(c.isem().epsilon_mode == learning::EpsilonMode::relative);
  CHECK(c.isem().rollout_episodes == 50);
  CHECK_FALSE(c.restrict_to_initiation_sets);
  CHECK(c.isem().poem.weights == learning::RewardWeights::clipped);
  CHECK(*c.isem().poem.weight_clip == 100.0);
  CHECK(c.isem().poem.temper_iterations == 10);
  CHECK(c.evaluation.estimators.size() == 4);
  // The baseline has one cell per (rho, K, repetition), reactive and without slots.
  std::size_t baseline = 0;
  for (const auto& k : experiments::enumerate_cells(c))
    if (k.algorithm == experiments::algorithm_named("frequency")) {
      ++baseline;
      CHECK((k.M == 1 && k.Q == 1));
    }
  CHECK(baseline == 2u * 3u);
  CHECK(experiments::parse_sweep_config(minimal(), "cfg.json").restrict_to_initiation_sets);  // default on

  auto bad = [&](auto edit, const std::string& message) {
    auto b = minimal();
    edit(b);
    CHECK_THAT(error_of(b), Catch::Contains(message));
  };
  bad([](json& b) { b["algorithms"] = json::array({"isem-best"}); }, "algorithms");
  bad([](json& b) { b["isem"] = {{"select", "likelihood"}}; }, "isem.select: expected one of");
  bad([](json& b) { b["isem"] = {{"epsilon_mode", "percent"}}; }, "isem.epsilon_mode");
  bad([](json& b) { b["isem"] = {{"rollout_episodes", 0}}; }, "isem.rollout_episodes");
  bad([](json& b) { b["restrict_to_initiation_sets"] = "yes"; }, "restrict_to_initiation_sets: expected true or false");
  bad([](json& b) { b["poem"] = {{"weights", "heavy"}}; }, "poem.weights");
  bad([](json& b) { b["poem"] = {{"weight_clip", 3.0}}; }, "poem.weight_clip: expected only with");
  bad([](json& b) { b["poem"] = {{"temper", 0.0}}; }, "poem.temper");
  bad([](json& b) { b["poem"] = {{"temper_schedule", "geometric"}}; }, "poem.temper_iterations");
  bad([](json& b) { b["poem"] = {{"prior", -1.0}}; }, "poem.prior");
  bad([](json& b) { b["evaluation"] = {{"estimators", json::array({"eq1", "eq1"})}}; }, "evaluation.estimators");
  bad([](json& b) { b["evaluation"] = {{"estimators", json::array({"dr"})}}; }, "evaluation.estimators");
}

// ---- paths in a config: relative to the config file, never to the working folder ----

#include <filesystem>
#include <fstream>

#include "experiments/dpomdp/dpomdp_sweep.hpp"
#include "tests/test_temp_dir.hpp"

namespace {

std::string write_config(const std::filesystem::path& dir, const std::string& scenario) {
  json j = minimal();
  j["scenario"] = scenario;
  const std::filesystem::path file = dir / "cfg.json";
  std::ofstream(file) << j.dump();
  return file.string();
}

std::string load_error(const std::string& file) {
  try {
    experiments::load_sweep_config(file);
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a committed config finds its scenario whatever the working folder", "[sweep_config][paths]") {
  const std::string source = MACDEC_SOURCE_DIR;
  const auto c = experiments::load_sweep_config(source + "/configs/quick.json");
  CHECK(c.scenario == "configs/scenarios/sar.json");  // as written: the stored config says so
  CHECK(c.scenario_file == source + "/configs/scenarios/sar.json");  // found from the folder above configs/
  CHECK(c.scenario_path() == c.scenario_file);
  // The Dec-POMDP sweep's problem files the same way.
  const auto d = experiments::dpomdp::load_sweep_config(source + "/configs/dpomdp.json");
  REQUIRE(d.problems.size() == 3);
  CHECK(d.problems[0].file == "configs/problems/dectiger.dpomdp");
  CHECK(d.problems[0].path == source + "/configs/problems/dectiger.dpomdp");
}

TEST_CASE("a config's scenario is relative to the config file, nearest folder first", "[sweep_config][paths]") {
  const std::filesystem::path dir = test_support::fresh_temp_dir("paths");
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "s.json") << "{}";
  std::ofstream(dir / "s.json") << "{}";
  // In the config's own folder.
  CHECK(experiments::load_sweep_config(write_config(dir, "sub/s.json")).scenario_file == (dir / "sub" / "s.json").string());
  // From a config in a subfolder: the folder above.
  std::filesystem::create_directories(dir / "sub" / "cfgs");
  CHECK(experiments::load_sweep_config(write_config(dir / "sub" / "cfgs", "s.json")).scenario_file ==
        (dir / "sub" / "s.json").string());
  // Absolute: as written.
  CHECK(experiments::load_sweep_config(write_config(dir / "sub" / "cfgs", (dir / "s.json").string())).scenario_file ==
        (dir / "s.json").string());
  // A built-in name through $MACDEC_SCENARIO_DIR, as `simulate --scenario` takes it.
  ::setenv("MACDEC_SCENARIO_DIR", (std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios").c_str(), 1);
  CHECK(experiments::load_sweep_config(write_config(dir, "sar-obstacles")).scenario_file ==
        std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar-obstacles.json");
  ::unsetenv("MACDEC_SCENARIO_DIR");
}

TEST_CASE("a config's missing scenario names the config, the field and where it looked", "[sweep_config][paths]") {
  const std::filesystem::path dir = test_support::fresh_temp_dir("missing");
  const std::string file = write_config(dir, "sar-heavy.json");
  const std::string message = load_error(file);
  CHECK_THAT(message, Catch::StartsWith(file + ": scenario: expected a scenario file (or a built-in scenario name), "
                                               "relative to the config file's folder or a folder above it, got "
                                               "\"sar-heavy.json\": not found; looked in " +
                                        (dir / "sar-heavy.json").string() + ", " +
                                        (dir.parent_path() / "sar-heavy.json").string() + ", "));
  CHECK_THAT(message, Catch::Contains(", /sar-heavy.json"));
  // Never the working folder: a file there is not found.
  const auto cwd = std::filesystem::current_path();
  const std::filesystem::path elsewhere = test_support::fresh_temp_dir("elsewhere");
  std::ofstream(elsewhere / "only-here.json") << "{}";
  std::filesystem::current_path(elsewhere);
  const std::string error = load_error(write_config(dir, "only-here.json"));
  std::filesystem::current_path(cwd);
  CHECK_THAT(error, Catch::Contains("got \"only-here.json\": not found"));
}
