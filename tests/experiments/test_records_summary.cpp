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

namespace {

const ClaimResult& claim(const std::vector<ClaimResult>& cs, const std::string& id) {
  for (const auto& c : cs)
    if (c.id == id) return c;
  FAIL("no claim " << id);
  return cs.front();
}

// 10 repetitions with paired t exactly t_want: 5 differences mu + e, 5 mu - e give mean mu, sd
// e sqrt(10/9), se e / 3, so t = 3 mu / e.
double with_t(int rep, double mu, double t_want) { return mu + (rep % 2 ? 1 : -1) * 3.0 * mu / t_want; }

}  // namespace

TEST_CASE("claims C4: the narrowing of the gap is a paired t of the gap difference", "[claims]") {
  // iSEM beats PoEM clearly at Q = 1 and Q = 10 (paired, tiny noise); the gap is 1.0 at Q = 1 and
  // `gap10` at Q = 10, with independent noise of sd 0.1 in each gap.
  auto records_for = [](double gap10) {
    std::map<CellKey, CellRecord> records;
    engine::RandomStream rng(3, {});
    for (int rep = 0; rep < 10; ++rep)
      for (int Q : {1, 10}) {
        const double poem = 1.0 + 0.01 * rep;
        const double gap = (Q == 1 ? 1.0 : gap10) + rng.normal(0.0, 0.1);
        auto p = make_record(experiments::algorithm_named("poem"), 0.85, 500, 1, Q, rep, poem);
        auto i = make_record(experiments::algorithm_named("isem"), 0.85, 500, 8, Q, rep, poem + gap);
        records[p.key] = p;
        records[i.key] = i;
      }
    return records;
  };
  ReferenceRow expert{"expert", 1.0, {1.0, 0.05, 0.002, 1000}, {}, {}};
  // A gap of 0.5 at Q = 10: the narrowing (about 0.5, se about 0.045) is far beyond t = 2.
  const ClaimResult narrows = claim(evaluate_claims(records_for(0.5), {expert}, "test_value"), "C4");
  CHECK(narrows.tested == 1);
  CHECK(narrows.verdict == Verdict::held);
  CHECK(narrows.verdict_holm == Verdict::held);
  CHECK(narrows.details.back().find("(narrows)") != std::string::npos);
  // A gap of 0.98: the mean gap at Q = 10 is below that at Q = 1 (the old point rule said
  // "narrows"), but the narrowing of 0.02 is within the noise and the threshold: not held.
  const auto recs = records_for(0.98);
  const ClaimResult flat = claim(evaluate_claims(recs, {expert}, "test_value"), "C4");
  CHECK(flat.tested == 1);
  CHECK(flat.verdict == Verdict::not_held);
  CHECK(flat.details.back().find("(does not narrow)") != std::string::npos);
  // The case is what it says: the point gaps are ordered as the old rule wanted.
  double g1 = 0, g10 = 0;
  for (int rep = 0; rep < 10; ++rep) {
    g1 += recs.at({experiments::algorithm_named("isem"), 0.85, 500, 8, 1, rep}).metrics.test_value - recs.at({experiments::algorithm_named("poem"), 0.85, 500, 1, 1, rep}).metrics.test_value;
    g10 += recs.at({experiments::algorithm_named("isem"), 0.85, 500, 8, 10, rep}).metrics.test_value - recs.at({experiments::algorithm_named("poem"), 0.85, 500, 1, 10, rep}).metrics.test_value;
  }
  INFO("mean gaps " << g1 / 10 << " and " << g10 / 10);
  CHECK(std::abs(g10 - g1) / 10 < 0.1);
}

TEST_CASE("claims C5: lower variance is an F test", "[claims]") {
  ReferenceRow expert{"expert", 1.0, {1.0, 0.05, 0.002, 1000}, {}, {}};
  // Three repetitions: sd 1 against sd 0.5, far beyond the threshold, but F = 4 on (2, 2) degrees
  // of freedom has p = 1 / (1 + 4) = 0.2: not held (the old point rule said held).
  std::map<CellKey, CellRecord> few;
  const double poem3[] = {0, 1, 2}, isem3[] = {0, 0.5, 1};
  for (int rep = 0; rep < 3; ++rep) {
    auto p = make_record(experiments::algorithm_named("poem"), 0.85, 500, 1, 3, rep, poem3[rep]);
    auto i = make_record(experiments::algorithm_named("isem"), 0.85, 500, 8, 3, rep, isem3[rep]);
    few[p.key] = p;
    few[i.key] = i;
  }
  const ClaimResult c = claim(evaluate_claims(few, {expert}, "test_value"), "C5");
  REQUIRE(c.comparisons.size() == 1);
  CHECK(c.comparisons[0].p == Approx(0.2).epsilon(1e-12));
  CHECK(c.verdict == Verdict::not_held);
  // Ten repetitions of the same spreads (sd ratio 2, F = 4 on (9, 9)): p about 0.024, held.
  std::map<CellKey, CellRecord> many;
  for (int rep = 0; rep < 10; ++rep) {
    const double z = rep % 2 ? 1.0 : -1.0;
    auto p = make_record(experiments::algorithm_named("poem"), 0.85, 500, 1, 3, rep, 1.0 + z);
    auto i = make_record(experiments::algorithm_named("isem"), 0.85, 500, 8, 3, rep, 1.0 + 0.5 * z);
    many[p.key] = p;
    many[i.key] = i;
  }
  const ClaimResult m = claim(evaluate_claims(many, {expert}, "test_value"), "C5");
  REQUIRE(m.comparisons.size() == 1);
  CHECK(m.comparisons[0].p == Approx(f_test_greater({-1, 1, -1, 1, -1, 1, -1, 1, -1, 1},
                                                    {-.5, .5, -.5, .5, -.5, .5, -.5, .5, -.5, .5}).p).epsilon(1e-12));
  CHECK(m.comparisons[0].p < 0.05);
  CHECK(m.verdict == Verdict::held);
}

TEST_CASE("claims: Holm-adjusted verdicts beside the raw ones; t of underflowing differences", "[claims]") {
  // Three learner groups, each paired against the frequency baseline with t = 2.2 exactly over 10
  // repetitions: raw p = P(T_9 >= 2.2) = 0.0276 each, held by t >= 2; Holm multiplies the
  // smallest by 3: 0.083 > 0.05, so none stays held. One group alone stays held.
  auto records_for = [](std::vector<int> Qs) {
    std::map<CellKey, CellRecord> records;
    for (int rep = 0; rep < 10; ++rep) {
      auto f = make_record(experiments::algorithm_named("frequency"), 0.5, 500, 1, 1, rep, 0.0);
      f.metrics.onpolicy_value = 1.0;
      records[f.key] = f;
      for (int Q : Qs) {
        auto p = make_record(experiments::algorithm_named("poem"), 0.5, 500, 1, Q, rep, 0.0);
        p.metrics.onpolicy_value = 1.0 + with_t(rep, 0.3, 2.2);
        records[p.key] = p;
      }
    }
    return records;
  };
  const ClaimResult three = claim(evaluate_claims(records_for({1, 2, 3}), {}, "onpolicy_value"), "frequency");
  REQUIRE(three.tested == 3);
  CHECK(three.held == 3);
  CHECK(three.verdict == Verdict::held);
  CHECK(three.held_holm == 0);
  CHECK(three.verdict_holm == Verdict::not_held);
  const double p = t_upper_p(2.2, 9);
  for (const auto& k : three.comparisons) {
    CHECK(k.p == Approx(p).epsilon(1e-9));
    CHECK(k.p_holm == Approx(3 * p).epsilon(1e-9));
  }
  const ClaimResult one = claim(evaluate_claims(records_for({2}), {}, "onpolicy_value"), "frequency");
  CHECK(one.verdict_holm == Verdict::held);
  CHECK(claims_markdown({three}).find("held (3/3; Holm: did not hold 0/3)") != std::string::npos);
  const auto j = claims_json({three});
  CHECK(j[0]["verdict_holm"] == "did not hold");
  CHECK(j[0]["comparisons"].size() == 3);

  // Differences whose squares underflow: one repetition 1e-200 above, nine equal: t = 1, not inf.
  std::map<CellKey, CellRecord> tiny;
  for (int rep = 0; rep < 10; ++rep) {
    auto po = make_record(experiments::algorithm_named("poem"), 0.85, 50, 1, 3, rep, 0.0);
    auto is = make_record(experiments::algorithm_named("isem"), 0.85, 50, 4, 3, rep, rep == 0 ? 1e-200 : 0.0);
    tiny[po.key] = po;
    tiny[is.key] = is;
  }
  const ClaimResult c2 = claim(evaluate_claims(tiny, {}, "test_value"), "C2");
  REQUIRE(c2.details.size() == 1);
  CHECK(c2.details[0].find("t=1,") != std::string::npos);
  CHECK(c2.details[0].find("t=inf") == std::string::npos);
}
