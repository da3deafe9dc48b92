#include <cmath>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"
#include "experiments/sweep/audit_report.hpp"
#include "experiments/sweep/claims.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  return test_support::fresh_temp_dir(name);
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
    store.append(make_record(experiments::algorithm_named("poem"), 0.85, 20, 1, 1, 0, 1.5));
    store.append(make_record(experiments::algorithm_named("isem"), 0.85, 20, 2, 1, 0, 2.5));
  }
  // A writer that died mid-line.
  { std::ofstream(path, std::ios::app) << R"({"algorithm":"poem","rho":0.8)"; }
  RecordStore store(path);
  store.load();
  REQUIRE(store.records().size() == 2);
  CHECK(store.contains({experiments::algorithm_named("isem"), 0.85, 20, 2, 1, 0}));
  const auto& r = store.records().at({experiments::algorithm_named("isem"), 0.85, 20, 2, 1, 0});
  CHECK(r.metrics.test_value == 2.5);
  CHECK(r.metrics.best_eval_per_iteration == std::vector<double>{2.4, 2.5});
  CHECK(r.metrics.learn_seconds == 1.25);
  // The partial line was cut from the file, so a new append starts on a fresh line.
  store.append(make_record(experiments::algorithm_named("poem"), 0.85, 40, 1, 1, 0, 3.0));
  RecordStore again(path);
  again.load();
  CHECK(again.records().size() == 3);
}

TEST_CASE("a damaged record in the middle is an error naming the line", "[records]") {
  const auto dir = temp_dir("damaged");
  const std::string path = (dir / "records.jsonl").string();
  {
    std::ofstream out(path);
    out << to_json(make_record(experiments::algorithm_named("poem"), 0.5, 10, 1, 1, 0, 1.0)).dump() << "\n";
    out << "{not json}\n";
    out << to_json(make_record(experiments::algorithm_named("poem"), 0.5, 10, 1, 1, 1, 1.0)).dump() << "\n";
  }
  RecordStore store(path);
  CHECK_THROWS_WITH(store.load(), Catch::Contains("records.jsonl:2: ") && Catch::Contains("not valid JSON"));
}

TEST_CASE("summary statistics equal a direct recomputation", "[summary]") {
  std::map<CellKey, CellRecord> records;
  engine::RandomStream rng(3, {});
  std::vector<double> poem_values;
  for (int rep = 0; rep < 7; ++rep) {
    const double v = rng.normal(1.0, 0.3);
    poem_values.push_back(v);
    auto r = make_record(experiments::algorithm_named("poem"), 0.75, 50, 1, 3, rep, v);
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
      auto p = make_record(experiments::algorithm_named("poem"), 0.85, K, 1, 10, rep, poem);
      // iSEM: never below PoEM on the same data, with a smaller spread.
      auto i = make_record(experiments::algorithm_named("isem"), 0.85, K, 8, 10, rep, base + 0.5 + rng.normal(0.0, 0.05));
      records[p.key] = p;
      records[i.key] = i;
    }
  const auto claims = evaluate_claims(records, {}, "test_value");
  auto find = [&](const std::vector<ClaimResult>& cs, const std::string& id) {
    for (const auto& c : cs)
      if (c.id == id) return c;
    FAIL("no claim " << id);
    return ClaimResult{};
  };
  CHECK(find(claims, "C1").verdict == Verdict::held);
  CHECK(find(claims, "C1").tested == 2);
  CHECK(find(claims, "C2").verdict == Verdict::held);
  CHECK(find(claims, "C5").verdict == Verdict::held);
  CHECK(find(claims, "C3").verdict == Verdict::not_tested);  // one M only
  CHECK(find(claims, "C4").verdict == Verdict::not_tested);  // one Q only
  CHECK(find(claims, "frequency").verdict == Verdict::not_tested);  // no baseline in the records
  CHECK(find(claims, "expert").verdict == Verdict::not_tested);     // no expert, and not on-policy

  // Now make PoEM the better one: C2 must fail.
  auto worse = records;
  for (auto& [k, r] : worse)
    if (k.algorithm == experiments::algorithm_named("poem")) r.metrics.test_value += 5.0;
  CHECK(find(evaluate_claims(worse, {}, "test_value"), "C2").verdict == Verdict::not_held);

  // Differences far below the effect-size threshold are "no difference", never "held", even with
  // zero spread (the eq. 1 values of 1e-219 of the committed sweeps before this rule).
  auto tiny = records;
  for (auto& [k, r] : tiny) r.metrics.test_value = (k.algorithm == experiments::algorithm_named("isem") ? 2e-219 : 1e-219) * (1 + k.K);
  ReferenceRow expert{"expert", 1.0, {1.44, 0.05, 0.002, 1000}, {}, {}};
  const auto tiny_claims = evaluate_claims(tiny, {expert}, "test_value");
  CHECK(find(tiny_claims, "C2").verdict == Verdict::no_difference);
  CHECK(find(tiny_claims, "C2").no_difference == 2);
  CHECK(find(tiny_claims, "C1").verdict == Verdict::no_difference);
  // The threshold is 0.05 x max(|expert|, pooled sd): a gain of 0.06 with t >> 2 is below
  // 0.05 x 1.44 = 0.072 and so no difference; a gain of 0.1 is better.
  for (double gain : {0.06, 0.1}) {
    auto shifted = records;
    for (auto& [k, r] : shifted)
      if (k.algorithm == experiments::algorithm_named("isem")) {
        const CellKey pk{experiments::algorithm_named("poem"), k.rho, k.K, 1, k.Q, k.repetition};
        r.metrics.test_value = records.at(pk).metrics.test_value + gain + 1e-3 * k.repetition;
      }
    const auto c2 = find(evaluate_claims(shifted, {expert}, "test_value"), "C2");
    CHECK(c2.verdict == (gain < 0.072 ? Verdict::no_difference : Verdict::held));
  }
}

TEST_CASE("claims: learners against the frequency baseline and the expert, on-policy", "[claims]") {
  std::map<CellKey, CellRecord> records;
  for (int rep = 0; rep < 10; ++rep) {
    const double noise = 0.01 * (rep % 3);
    auto f = make_record(experiments::algorithm_named("frequency"), 0.5, 500, 1, 1, rep, 0.0);
    f.metrics.onpolicy_value = 1.4 + noise;
    auto p = make_record(experiments::algorithm_named("poem"), 0.5, 500, 1, 10, rep, 0.0);
    p.metrics.onpolicy_value = 0.4 + noise;  // far below the baseline
    auto r = make_record(experiments::algorithm_named("isem-rollouts"), 0.5, 500, 8, 10, rep, 0.0);
    r.metrics.onpolicy_value = 1.6 + noise;  // above the baseline and above the expert
    for (auto* x : {&f, &p, &r}) records[x->key] = *x;
  }
  ReferenceRow expert{"expert", 1.0, {1.44, 0.3, 0.01, 1000}, {}, {}};
  const auto claims = evaluate_claims(records, {expert}, "onpolicy_value");
  for (const auto& c : claims) {
    INFO(c.id);
    if (c.id == "frequency") {
      CHECK(c.tested == 2);  // poem and isem-rollouts, each paired with the baseline
      CHECK(c.held == 1);
      CHECK(c.verdict == Verdict::partly);
    }
    if (c.id == "expert") {
      CHECK(c.tested == 3);
      CHECK(c.held == 1);  // only iSEM by rollouts: 1.61 against 1.44
    }
  }
  const std::string table = head_to_head_markdown(records, {expert}, "onpolicy_value");
  CHECK(table.find("| poem | isem-rollouts |") != std::string::npos);
  CHECK(table.find("| frequency | isem-rollouts |") != std::string::npos);
  CHECK(table.find("| expert | isem-rollouts |") != std::string::npos);
  CHECK(claims_markdown(claims).find("| frequency |") != std::string::npos);
}

TEST_CASE("the sweep's estimator audit: overall and within-group rank correlations, best estimator", "[audit]") {
  std::map<CellKey, CellRecord> records;
  for (int rep = 0; rep < 5; ++rep)
    for (Algorithm a : {experiments::algorithm_named("poem"), experiments::algorithm_named("isem")}) {
      auto r = make_record(a, 0.85, 100, a == experiments::algorithm_named("poem") ? 1 : 8, 3, rep, 0.0);
      const double truth = (a == experiments::algorithm_named("isem") ? 10.0 : 0.0) + rep;
      r.metrics.onpolicy_value = truth;
      // "good" ranks every controller as the truth does; "flip" ranks within groups backwards but
      // keeps the groups apart; "none" is undefined everywhere.
      r.metrics.estimates["good"] = {2.0 * truth, 0.0, 1, 1.0, 1.0};
      r.metrics.estimates["flip"] = {(a == experiments::algorithm_named("isem") ? 10.0 : 0.0) - rep, 0.0, 1, 1.0, 1.0};
      r.metrics.estimates["none"] = {std::nan(""), 0.0, 0, 0.0, 0.0};
      records[r.key] = r;
    }
  const SweepAudit audit = estimator_audit(records, {"good", "flip", "none"});
  CHECK(audit.best_estimator == "good");
  REQUIRE(audit.within.at("good").spearman);
  CHECK(*audit.within.at("good").spearman == Approx(1.0));
  CHECK(*audit.within.at("flip").spearman == Approx(-1.0));
  CHECK(audit.within.at("flip").groups == 2);
  CHECK_FALSE(audit.within.at("none").spearman);
  for (const auto& r : audit.rows)
    if (r.overall && r.estimator == "flip") {
      // Overall, the groups' separation gives "flip" a positive correlation although it ranks
      // every group backwards: why the within-group figure is reported beside it.
      REQUIRE(r.stats.spearman);
      CHECK(*r.stats.spearman > 0.4);
      // Estimates minus truths: poem rep r: -2r; isem rep r: -2r; mean -4.
      CHECK(*r.stats.bias == Approx(-4.0));
    }
  const std::string md = audit_markdown(audit);
  CHECK(md.find("| good | 10 | 0 |") != std::string::npos);
  CHECK(md.find("| none | 10 | 10 |") != std::string::npos);
  CHECK(audit_json(audit).at("within_groups").at("flip").at("groups") == 2);
  CHECK(audit_csv(audit).find("good,all,,,,,,10,0,") != std::string::npos);
}
