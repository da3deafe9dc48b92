// Grid axes as data (experiments/sweep/grid_axes.hpp): a numeric field of a learner section or of
// the evaluation as an axis of the sweep. The independent evidence of a cell's record is the
// same sweep run without the axis, with that value set in the section.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A tiny sweep of the real SAR scenario with the batch learners (fast).
json axis_config(const fs::path& out, const std::string& name) {
  json j = json::parse(R"({
    "grid": {"rho": [0.85], "K": [20], "M": [1], "Q": [1]},
    "algorithms": ["frequency", "awr"], "repetitions": 2, "seed": 5,
    "awr": {"greedy": false},
    "evaluation": {"eval_min": 10, "test_episodes": 30, "onpolicy_episodes": 20, "reference_episodes": 20},
    "figures": [{"name": "k", "x": "K"}]
  })");
  j["name"] = name;
  j["scenario"] = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  j["output_dir"] = out.string();
  return j;
}

json parse_minimal_with(const json& grid_extra, const json& algorithms = json::array({"frequency", "awr"})) {
  json j = json::parse(R"({"name": "t", "scenario": "configs/scenarios/sar.json",
                           "grid": {"rho": [0.85], "K": [20], "M": [1], "Q": [1]}, "repetitions": 1, "seed": 1})");
  j["algorithms"] = algorithms;
  for (const auto& [k, v] : grid_extra.items()) j["grid"][k] = v;
  return j;
}

std::string error_of(const json& j) {
  try {
    parse_sweep_config(j, "cfg.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  FAIL("config was accepted");
  return "";
}

std::map<CellKey, CellRecord> run_and_read(const json& j) {
  SweepOptions options;
  options.threads = 2;
  options.figures = true;
  const SweepConfig config = parse_sweep_config(j, "axes.json");
  REQUIRE(run_sweep(config, options).complete);
  return read_record_file((fs::path(config.output_dir) / "records.jsonl").string());
}

// A record's metrics without the timings and without the key's axes: what must reproduce.
json metrics_of(const CellRecord& r) {
  CellRecord plain = r;
  plain.key.axes.clear();
  return to_json(plain, false);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("a learner field as a grid axis gives one cell per value, and only to the learners that read it",
          "[sweep][axes]") {
  const SweepConfig c = parse_sweep_config(parse_minimal_with({{"awr.beta", {0.5, 4}}}), "cfg.json");
  REQUIRE(c.grid.axes.size() == 1u);
  CHECK(c.grid.axes[0].name == "awr.beta");
  CHECK(c.axis_settings.size() == 2u);
  const auto cells = enumerate_cells(c);
  REQUIRE(cells.size() == 3u);  // frequency once, awr per beta
  int awr = 0;
  for (const auto& k : cells) {
    if (std::string(algorithm_name(k.algorithm)) == "frequency") {
      CHECK(k.axes.empty());
    } else {
      REQUIRE(k.axes.size() == 1u);
      ++awr;
    }
  }
  CHECK(awr == 2);
  // Each value reaches the learner's own typed settings.
  const auto& learner = learner_of(algorithm_named("awr"));
  CHECK(c.settings_of(learner, {{"awr.beta", 0.5}}).to_json().at("awr").at("beta") == 0.5);
  CHECK(c.settings_of(learner, {{"awr.beta", 4.0}}).to_json().at("awr").at("beta") == 4.0);
}

TEST_CASE("bad grid axes are refused naming the file, the axis and what was expected", "[sweep][axes]") {
  CHECK_THAT(error_of(parse_minimal_with({{"awr.betta", {1}}})),
             Catch::Contains("cfg.json") && Catch::Contains("awr.betta") &&
                 Catch::Contains("SECTION.FIELD naming a numeric field of a learner or of the evaluation") &&
                 Catch::Contains("\"awr.beta\""));
  CHECK_THAT(error_of(parse_minimal_with({{"rhoo", {1}}})), Catch::Contains("rhoo") && Catch::Contains("\"rho\""));
  // A text or boolean field is not an axis.
  CHECK_THAT(error_of(parse_minimal_with({{"awr.greedy", {1}}})), Catch::Contains("awr.greedy"));
  // The learner refuses the value as it would refuse it in its section.
  CHECK_THAT(error_of(parse_minimal_with({{"awr.beta", {1, -2}}})),
             Catch::Contains("cfg.json") && Catch::Contains("awr.beta") && Catch::Contains("awr.beta=-2"));
  CHECK_THAT(error_of(parse_minimal_with({{"mcem.iterations", {2.5}}}, {"mcem"})),
             Catch::Contains("mcem.iterations") && Catch::Contains("expected an integer"));
  CHECK_THAT(error_of(parse_minimal_with({{"awr.beta", {1, 1}}})), Catch::Contains("expected distinct values"));
  CHECK_THAT(error_of(parse_minimal_with({{"mcem.epsilon", {0.1}}}, {"poem"})),
             Catch::Contains("mcem.epsilon") && Catch::Contains("none of them reads section \"mcem\""));
  CHECK_THAT(error_of(parse_minimal_with({{"evaluation.reference_episodes", {10, 20}}})),
             Catch::Contains("evaluation.reference_episodes") && Catch::Contains("shared by every cell"));
  json both = parse_minimal_with({{"awr.beta", {1, 2}}});
  both["awr"] = {{"beta", 3}};
  CHECK_THAT(error_of(both), Catch::Contains("awr.beta") && Catch::Contains("also set in section \"awr\""));
  json figure = parse_minimal_with({{"awr.beta", {1, 2}}});
  figure["figures"] = json::array({{{"name", "b"}, {"x", "awr.beta"}, {"where", {{"awr.beta", 3}}}}});
  CHECK_THAT(error_of(figure), Catch::Contains("figures[0].where") && Catch::Contains("expected a value of grid.awr.beta"));
  // 100 x 100 combinations: refused by their number, before any is parsed.
  json many = json::array(), more = json::array();
  for (int i = 1; i <= 100; ++i) {
    many.push_back(0.01 * i);
    more.push_back(i);
  }
  CHECK_THAT(error_of(parse_minimal_with({{"awr.beta", many}, {"awr.w_max", more}})),
             Catch::Contains("grid.") && Catch::Contains("more than 4096 combinations"));
  // Integer axes are held exactly: beyond 2^53 is out of range.
  CHECK_THAT(error_of(parse_minimal_with({{"mcem.iterations", {std::int64_t{1} << 60}}}, {"mcem"})),
             Catch::Contains("mcem.iterations") && Catch::Contains("expected an integer in"));
}

TEST_CASE("two values of a learner field give two cells whose records are the runs with that value", "[sweep][axes]") {
  const fs::path base = test_support::temp_path("axes");
  fs::remove_all(base);
  json with_axis = axis_config(base / "axis", "axis");
  with_axis["grid"]["awr.beta"] = {0.2, 5};
  with_axis["figures"].push_back({{"name", "beta"}, {"x", "awr.beta"}});
  const auto records = run_and_read(with_axis);
  REQUIRE(records.size() == 2u * 3u);  // repetitions x (frequency + awr at two betas)

  std::map<double, std::vector<const CellRecord*>> awr_by_beta;
  for (const auto& [key, r] : records)
    if (std::string(algorithm_name(key.algorithm)) == "awr") {
      REQUIRE(key.axes.size() == 1u);
      CHECK(key.axes[0].name == "awr.beta");
      awr_by_beta[key.axes[0].value].push_back(&r);
    } else {
      CHECK(key.axes.empty());
    }
  REQUIRE(awr_by_beta.size() == 2u);
  // Different values, different records.
  CHECK(metrics_of(*awr_by_beta.at(0.2)[0]) != metrics_of(*awr_by_beta.at(5.0)[0]));

  // Each cell equals the sweep that sets the value in the learner's section.
  for (const double beta : {0.2, 5.0}) {
    json plain = axis_config(base / ("plain" + std::to_string(beta)), "plain");
    plain["awr"]["beta"] = beta;
    const auto expected = run_and_read(plain);
    std::size_t matched = 0;
    for (const auto& [key, r] : expected)
      if (std::string(algorithm_name(key.algorithm)) == "awr") {
        CellKey k = key;
        k.axes = {{"awr.beta", beta}};
        REQUIRE(records.count(k));
        CHECK(metrics_of(records.at(k)) == metrics_of(r));
        ++matched;
      }
    CHECK(matched == 2u);
  }

  // The records carry the value; the summary and the claims group by it.
  const std::string lines = read_text(base / "axis" / "records.jsonl");
  CHECK_THAT(lines, Catch::Contains(R"("axes":{"awr.beta":0.2})") && Catch::Contains(R"("axes":{"awr.beta":5})"));
  CHECK_THAT(read_text(base / "axis" / "summary.csv"), Catch::StartsWith("algorithm,rho,K,M,Q,awr.beta,"));
  const json summary = engine::read_json_file((base / "axis" / "summary.json").string());
  int with_axes = 0;
  for (const auto& cell : summary.at("cells")) with_axes += cell.contains("axes");
  CHECK(with_axes == 2);
  // The figure against the axis: awr's two points, the baseline (which does not read it) a line.
  const std::string dat = read_text(base / "axis" / "fig_test_value_beta.dat");
  CHECK_THAT(dat, Catch::Contains("\n0.2 ") && Catch::Contains("\n5 "));
  CHECK_THAT(read_text(base / "axis" / "fig_test_value_beta.gp"),
             Catch::Contains("set xlabel 'awr.beta'") && Catch::Contains("with lines dt 2 lw 2 title 'frequency"));
  CHECK_THAT(read_text(base / "axis" / "claims.md"), Catch::Contains("awr rho=0.85 K=20 M=1 Q=1 awr.beta=0.2") &&
                                                             Catch::Contains("awr rho=0.85 K=20 M=1 Q=1 awr.beta=5"));
}

TEST_CASE("an evaluation field as an axis: the smaller D_test is the first episodes of the larger one", "[sweep][axes]") {
  const fs::path base = test_support::temp_path("eval_axis");
  fs::remove_all(base);
  json with_axis = axis_config(base / "axis", "axis");
  with_axis["evaluation"].erase("test_episodes");
  with_axis["grid"]["evaluation.test_episodes"] = {20, 30};
  const auto records = run_and_read(with_axis);
  REQUIRE(records.size() == 2u * 2u * 2u);  // the axis applies to every learner
  for (const int n : {20, 30}) {
    json plain = axis_config(base / ("plain" + std::to_string(n)), "plain");
    plain["evaluation"]["test_episodes"] = n;
    for (const auto& [key, r] : run_and_read(plain)) {
      CellKey k = key;
      k.axes = {{"evaluation.test_episodes", static_cast<double>(n)}};
      REQUIRE(records.count(k));
      CHECK(metrics_of(records.at(k)) == metrics_of(r));
    }
  }
}
