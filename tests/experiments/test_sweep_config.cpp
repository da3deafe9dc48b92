#include <string>

#include <catch2/catch.hpp>

#include "experiments/json_fields.hpp"
#include "experiments/sweep/sweep_config.hpp"

using experiments::ConfigError;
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
  } catch (const ConfigError& e) {
    return e.what();
  }
  FAIL("config was accepted");
  return "";
}

}  // namespace

TEST_CASE("a valid sweep config parses with the spec's defaults", "[sweep_config]") {
  const auto c = experiments::parse_sweep_config(minimal(), "cfg.json");
  CHECK(c.output_dir == "results/tiny");
  CHECK(c.poem.tolerance == 1e-6);
  CHECK(c.poem.max_iterations == 300);
  CHECK(c.isem.epsilon == 0.05);
  CHECK(c.isem.t_max == 10);
  CHECK(c.evaluation.test_episodes == 1000);
  CHECK(c.eval_episodes(20) == 25);    // at least 25
  CHECK(c.eval_episodes(1000) == 250);  // K / 4
  // PoEM cells do not vary M: per repetition 2 K values x (1 PoEM + 2 iSEM).
  const auto cells = experiments::enumerate_cells(c);
  CHECK(cells.size() == 3u * 2u * 3u);
  for (const auto& k : cells)
    if (k.algorithm == experiments::Algorithm::poem) CHECK(k.M == 1);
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
    CHECK_THAT(error_of(j), Catch::Contains("grid.rho: expected a non-empty list"));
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
    CHECK_THAT(error_of(j), Catch::Contains("seed: missing required key"));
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
