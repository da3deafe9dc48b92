// End-to-end tests of the sweep runner on a tiny sweep of the real SAR scenario.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "experiments/sweep/cell_runner.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "sweep_fixtures.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using sweep_fixtures::records_without_timings;
using sweep_fixtures::tiny_config;

fs::path fresh_dir(const std::string& name) {
  const auto dir = test_support::temp_path("sweep_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

SweepOutcome run(const json& j, unsigned threads, std::size_t stop_after = 0, bool figures = false) {
  SweepOptions options;
  options.threads = threads;
  options.stop_after = stop_after;
  options.figures = figures;
  return run_sweep(parse_sweep_config(j, "tiny.json"), options);
}

}  // namespace

TEST_CASE("a tiny sweep runs end to end and its summary equals its records", "[sweep]") {
  const auto dir = fresh_dir("e2e");
  const json config = tiny_config(dir);
  const auto outcome = run(config, 2, 0, true);
  CHECK(outcome.complete);
  CHECK(outcome.total == 2u * 2u * 2u * 2u);  // reps x K x Q x (PoEM + iSEM M=2)
  for (const auto& f : sweep_output_files(parse_sweep_config(config, "tiny.json")))
    CHECK(fs::exists(dir / f));
  CHECK(engine::read_json_file((dir / "config.json").string()) == config);

  // Recompute mean and deviation of the test value of every group from the records.
  RecordStore store((dir / "records.jsonl").string());
  store.load();
  REQUIRE(store.records().size() == outcome.total);
  const json summary = engine::read_json_file((dir / "summary.json").string());
  REQUIRE(summary.at("cells").size() == 8u);
  for (const auto& cell : summary.at("cells")) {
    std::vector<double> values;
    for (const auto& [key, r] : store.records())
      if (algorithm_name(key.algorithm) == cell.at("algorithm").get<std::string>() && key.K == cell.at("K") &&
          key.M == cell.at("M") && key.Q == cell.at("Q"))
        values.push_back(r.metrics.test_value);
    REQUIRE(values.size() == 2u);
    const double mean = (values[0] + values[1]) / 2.0;
    const double sd = std::abs(values[0] - values[1]) / std::sqrt(2.0);
    const auto& s = cell.at("metrics").at("test_value");
    CHECK(s.at("n") == 2);
    CHECK(s.at("mean").get<double>() == Approx(mean).margin(1e-15));
    CHECK(s.at("sd").get<double>() == Approx(sd).margin(1e-15));
  }
  // iSEM's best evaluation value never decreases, and iSEM never ends below its first sample.
  for (const auto& [key, r] : store.records()) {
    const auto& best = r.metrics.best_eval_per_iteration;
    for (std::size_t i = 1; i < best.size(); ++i) CHECK(best[i] >= best[i - 1]);
  }
  const json refs = engine::read_json_file((dir / "references.json").string());
  CHECK(refs.size() == 2u);  // the expert and the behaviour policy at rho = 0.85

  // Rerunning a complete sweep does no new work.
  const auto again = run(config, 1);
  CHECK(again.run == 0u);
  CHECK(again.already_done == outcome.total);
}

TEST_CASE("a sweep stopped midway resumes to the same records and summary", "[sweep]") {
  const auto whole = fresh_dir("whole"), parts = fresh_dir("parts");
  run(tiny_config(whole), 2);
  const auto first = run(tiny_config(parts), 2, 3);
  CHECK_FALSE(first.complete);
  CHECK(first.run >= 3u);
  CHECK(first.run < first.total);
  CHECK_FALSE(fs::exists(parts / "summary.csv"));  // nothing final from an incomplete sweep
  const auto second = run(tiny_config(parts), 2);
  CHECK(second.complete);
  CHECK(second.already_done == first.run);
  CHECK(second.run == first.total - first.run);
  CHECK(records_without_timings(parts) == records_without_timings(whole));
  const json a = engine::read_json_file((whole / "claims.json").string()), b = engine::read_json_file((parts / "claims.json").string());
  CHECK(a == b);
}

TEST_CASE("a sweep gives the same records with 1 and 2 threads", "[sweep]") {
  const auto one = fresh_dir("one"), two = fresh_dir("two");
  run(tiny_config(one), 1);
  run(tiny_config(two), 2);
  CHECK(records_without_timings(one) == records_without_timings(two));
  CHECK(read_text(one / "references.json") == read_text(two / "references.json"));
}

TEST_CASE("iSEM selecting by rollouts and by an estimator, and the baseline, are thread-count invariant",
          "[sweep]") {
  const auto one = fresh_dir("select_one"), two = fresh_dir("select_two");
  auto config = [](const fs::path& dir) {
    json j = tiny_config(dir, "select");
    j["algorithms"] = json::array({"poem", "isem-rollouts", "isem-clipped", "frequency"});
    j["grid"]["Q"] = json::array({1});
    j["figures"][0]["where"]["Q"] = 1;
    j["isem"]["rollout_episodes"] = 8;
    return j;
  };
  run(config(one), 1);
  run(config(two), 2);
  const auto records = records_without_timings(one);
  CHECK(records == records_without_timings(two));
  std::size_t rollouts = 0, baseline = 0;
  for (const auto& r : records) {
    rollouts += r.at("algorithm") == "isem-rollouts";
    baseline += r.at("algorithm") == "frequency";
    CHECK(r.at("estimates").size() == 4u);  // the audit's four estimators on D_test
  }
  CHECK(rollouts == 4u);  // 2 K x 2 repetitions
  CHECK(baseline == 4u);
  CHECK(fs::exists(one / "estimator_audit.csv"));
}

TEST_CASE("bad sweeps are refused before anything is written", "[sweep]") {
  SECTION("a missing scenario") {
    const auto dir = fresh_dir("bad_scenario");
    json j = tiny_config(dir);
    j["scenario"] = "/nonexistent/scenario.json";
    CHECK_THROWS_WITH(run(j, 1), Catch::Contains("/nonexistent/scenario.json"));
    CHECK_FALSE(fs::exists(dir));
  }
  SECTION("a changed config in a folder that holds another sweep") {
    const auto dir = fresh_dir("changed");
    json j = tiny_config(dir);
    run(j, 2, 1);
    const std::string records_before = read_text(dir / "records.jsonl");
    j["seed"] = 12;
    CHECK_THROWS_WITH(run(j, 1), Catch::Contains("holds the results of a different config"));
    CHECK(read_text(dir / "records.jsonl") == records_before);
  }
}

TEST_CASE("shards 0/3, 1/3, 2/3 and a merge equal the single-process run", "[sweep][shard]") {
  const auto whole = fresh_dir("shard_whole"), sharded = fresh_dir("shard_parts");
  run(tiny_config(whole), 2);
  const SweepConfig config = parse_sweep_config(tiny_config(sharded), "tiny.json");
  SweepOptions options;
  options.threads = 2;
  options.figures = false;
  for (int i : {0, 2}) {
    options.shard = Shard{i, 3};
    const auto outcome = run_sweep(config, options);
    CHECK_FALSE(outcome.complete);
    CHECK(outcome.run == outcome.total);
  }
  options.shard.reset();
  // Shard 1 is missing: merge says so and writes nothing.
  CHECK_THROWS_WITH(merge_sweep(config, options), Catch::Contains("shard 1/3 is missing"));
  CHECK_FALSE(fs::exists(sharded / "records.jsonl"));
  options.shard = Shard{1, 3};
  run_sweep(config, options);
  options.shard.reset();
  const auto merged = merge_sweep(config, options);
  CHECK(merged.complete);
  CHECK(records_without_timings(sharded) == records_without_timings(whole));
  CHECK(engine::read_json_file((whole / "claims.json").string()) == engine::read_json_file((sharded / "claims.json").string()));
  const json a = engine::read_json_file((whole / "summary.json").string()), b = engine::read_json_file((sharded / "summary.json").string());
  CHECK(a.at("references") == b.at("references"));
}

TEST_CASE("iSEM with M = 1 is copied from the PoEM cell, and the copy equals running it", "[sweep]") {
  const auto dir = fresh_dir("alias");
  json config = tiny_config(dir);
  config["grid"]["M"] = {1, 2};
  config["grid"]["K"] = {10};
  const auto outcome = run(config, 2);
  REQUIRE(outcome.complete);
  RecordStore store((dir / "records.jsonl").string());
  store.load();
  // Run each iSEM M = 1 cell for real, in a folder of its own, and compare.
  json direct_config = config;
  const auto direct_dir = fresh_dir("alias_direct");
  direct_config["output_dir"] = direct_dir.string();
  const SweepConfig parsed = parse_sweep_config(direct_config, "tiny.json");
  SweepContext context(parsed, 2, 0);  // no on-policy memo: every cell really runs
  int compared = 0;
  for (const auto& [key, r] : store.records()) {
    if (key.algorithm != experiments::algorithm_named("isem") || key.M != 1) continue;
    REQUIRE(same_record_as(parsed, key).has_value());
    const CellRecord ran = context.run(key);
    CHECK(to_json(ran, false) == to_json(r, false));
    // And it is not trivially PoEM's own record: the key differs.
    CHECK(to_json(r, false).at("algorithm") == "isem");
    ++compared;
  }
  CHECK(compared == 2 * 2);  // repetitions x Q
}

TEST_CASE("sweep --reuse-from takes another sweep's records of the same experiment, reading only", "[sweep]") {
  const auto a_dir = fresh_dir("reuse_a"), b_dir = fresh_dir("reuse_b"), c_dir = fresh_dir("reuse_c");
  const json a = tiny_config(a_dir, "tiny_a");
  REQUIRE(run(a, 2).complete);
  // A partial last line in A (as a killed writer leaves it) must stay: B only reads A.
  { std::ofstream(a_dir / "records.jsonl", std::ios::app) << "{\"K\": 20, \"partial"; }
  const std::string a_text = read_text(a_dir / "records.jsonl");
  // A's reference rows are taken too, not simulated again: mark one, and B must show the mark.
  json refs = json::parse(read_text(a_dir / "references.json"));
  REQUIRE(refs.size() == 2u);  // the expert, the behaviour policy at rho = 0.85
  refs[1]["onpolicy_value"]["mean"] = 123.5;
  { std::ofstream(a_dir / "references.json") << refs.dump(2) << "\n"; }
  const std::string a_refs = read_text(a_dir / "references.json");

  json b = tiny_config(b_dir, "tiny_b");  // another name, a smaller grid: the same experiment
  b["grid"]["K"] = {20};
  b["figures"] = json::parse(R"([{"name": "q", "x": "Q"}])");
  SweepOptions options;
  options.threads = 2;
  options.figures = false;
  options.reuse_from = {a_dir.string()};
  const auto outcome = run_sweep(parse_sweep_config(b, "b.json"), options);
  CHECK(outcome.complete);
  CHECK(outcome.run == 0);  // every cell was taken
  CHECK(read_text(a_dir / "records.jsonl") == a_text);
  CHECK(read_text(a_dir / "references.json") == a_refs);
  CHECK(json::parse(read_text(b_dir / "references.json")) == refs);
  RecordStore b_store((b_dir / "records.jsonl").string());
  b_store.load();
  const auto a_records = read_record_file((a_dir / "records.jsonl").string());
  REQUIRE(b_store.records().size() == 8u);  // 2 reps x 2 Q x (PoEM + iSEM)
  for (const auto& [key, r] : b_store.records()) {
    REQUIRE(a_records.count(key) == 1);
    CHECK(to_json(r) == to_json(a_records.at(key)));
  }
  // Another experiment (other evaluation settings) is refused, naming what differs.
  json c = tiny_config(c_dir, "tiny_c");
  c["evaluation"]["test_episodes"] = 31;
  try {
    run_sweep(parse_sweep_config(c, "c.json"), options);
    FAIL("expected a refusal");
  } catch (const engine::InputError& e) {
    CHECK(e.file() == (a_dir / "experiment.json").string());
    CHECK(e.path() == "config.evaluation.test_episodes");
  }
  // Other fields of a learner are the same experiment, but that learner's cells are not taken:
  // PoEM and iSEM both read the "poem" section, so all four cells run again.
  json d = tiny_config(fresh_dir("reuse_d"), "tiny_d");
  d["grid"]["K"] = {20};
  d["grid"]["Q"] = {1};
  d["poem"]["max_iterations"] = 41;
  d["figures"] = json::parse(R"([{"name": "q", "x": "Q"}])");
  const auto other_fields = run_sweep(parse_sweep_config(d, "d.json"), options);
  CHECK(other_fields.complete);
  CHECK(other_fields.run == 4);
  // A folder that is not a sweep's.
  options.reuse_from = {(a_dir / "cache").string()};
  CHECK_THROWS_AS(run_sweep(parse_sweep_config(c, "c.json"), options), engine::InputError);
}
