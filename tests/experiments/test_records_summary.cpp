#include <cmath>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"

using namespace experiments;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("macdec_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

CellRecord make_record(Algorithm a, double rho, int K, int M, int Q, int rep, double value) {
  CellRecord r;
  r.key = {a, rho, K, M, Q, rep};
  r.metrics.test_value = value;
  r.metrics.onpolicy_value = value + 0.5;
  r.metrics.best_eval_per_iteration = {value - 0.1, value};
  r.metrics.learn_seconds = 1.25;
  return r;
}

}  // namespace

TEST_CASE("records round-trip, and a partial last line is dropped on resume", "[records]") {
  const auto dir = temp_dir("records");
  const std::string path = (dir / "records.jsonl").string();
  {
    RecordStore store(path);
    store.load();
    store.append(make_record(Algorithm::poem, 0.85, 20, 1, 1, 0, 1.5));
    store.append(make_record(Algorithm::isem, 0.85, 20, 2, 1, 0, 2.5));
  }
  // A writer that died mid-line.
  { std::ofstream(path, std::ios::app) << R"({"algorithm":"poem","rho":0.8)"; }
  RecordStore store(path);
  store.load();
  REQUIRE(store.records().size() == 2);
  CHECK(store.contains({Algorithm::isem, 0.85, 20, 2, 1, 0}));
  const auto& r = store.records().at({Algorithm::isem, 0.85, 20, 2, 1, 0});
  CHECK(r.metrics.test_value == 2.5);
  CHECK(r.metrics.best_eval_per_iteration == std::vector<double>{2.4, 2.5});
  CHECK(r.metrics.learn_seconds == 1.25);
  // The partial line was cut from the file, so a new append starts on a fresh line.
  store.append(make_record(Algorithm::poem, 0.85, 40, 1, 1, 0, 3.0));
  RecordStore again(path);
  again.load();
  CHECK(again.records().size() == 3);
}

TEST_CASE("a damaged record in the middle is an error naming the line", "[records]") {
  const auto dir = temp_dir("damaged");
  const std::string path = (dir / "records.jsonl").string();
  {
    std::ofstream out(path);
    out << to_json(make_record(Algorithm::poem, 0.5, 10, 1, 1, 0, 1.0)).dump() << "\n";
    out << "{not json}\n";
    out << to_json(make_record(Algorithm::poem, 0.5, 10, 1, 1, 1, 1.0)).dump() << "\n";
  }
  RecordStore store(path);
  CHECK_THROWS_WITH(store.load(), Catch::Contains("records.jsonl:2: damaged record"));
}

TEST_CASE("summary statistics equal a direct recomputation", "[summary]") {
  std::map<CellKey, CellRecord> records;
  engine::RandomStream rng(3, {});
  std::vector<double> poem_values;
  for (int rep = 0; rep < 7; ++rep) {
    const double v = rng.normal(1.0, 0.3);
    poem_values.push_back(v);
    auto r = make_record(Algorithm::poem, 0.75, 50, 1, 3, rep, v);
    records[r.key] = r;
  }
  const auto rows = summarize_records(records);
  REQUIRE(rows.size() == 1);
  double mean = 0;
  for (double v : poem_values) mean += v / 7.0;
  double ss = 0;
  for (double v : poem_values) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / 6.0);
  const Statistic& s = rows[0].metrics.at("test_value");
  CHECK(s.n == 7);
  CHECK(s.mean == Approx(mean).epsilon(1e-14));
  CHECK(s.sd == Approx(sd).epsilon(1e-12));
  CHECK(s.se == Approx(sd / std::sqrt(7.0)).epsilon(1e-12));
  CHECK(rows[0].metrics.at("onpolicy_value").mean == Approx(mean + 0.5).epsilon(1e-14));
  const std::string csv = summary_csv(rows, {});
  CHECK(csv.find("algorithm,rho,K,M,Q,test_value_mean,test_value_sd,test_value_se,test_value_n") == 0);
}

TEST_CASE("claims: a synthetic sweep where iSEM clearly beats PoEM and K helps", "[claims]") {
  std::map<CellKey, CellRecord> records;
  engine::RandomStream rng(11, {});
  for (int rep = 0; rep < 10; ++rep)
    for (int K : {50, 500}) {
      const double base = K == 50 ? 1.0 : 2.0;
      const double poem = base + rng.normal(0.0, 0.4);
      auto p = make_record(Algorithm::poem, 0.85, K, 1, 10, rep, poem);
      // iSEM: never below PoEM on the same data, with a smaller spread.
      auto i = make_record(Algorithm::isem, 0.85, K, 8, 10, rep, base + 0.5 + rng.normal(0.0, 0.05));
      records[p.key] = p;
      records[i.key] = i;
    }
  const auto claims = evaluate_claims(records, {});
  auto find = [&](const std::string& id) {
    for (const auto& c : claims)
      if (c.id == id) return c;
    FAIL("no claim " << id);
    return ClaimResult{};
  };
  CHECK(find("C1").verdict == Verdict::held);
  CHECK(find("C1").tested == 2);
  CHECK(find("C2").verdict == Verdict::held);
  CHECK(find("C5").verdict == Verdict::held);
  CHECK(find("C3").verdict == Verdict::not_tested);  // one M only
  CHECK(find("C4").verdict == Verdict::not_tested);  // one Q only

  // Now make PoEM the better one: C2 must fail.
  for (auto& [k, r] : records)
    if (k.algorithm == Algorithm::poem) r.metrics.test_value += 5.0;
  CHECK(verdict_name(evaluate_claims(records, {})[1].verdict) == std::string("did not hold"));
}
