#pragma once
// The paper's claims C1-C5 and two of our own (a learned controller beats the frequency
// baseline; ... beats the hand-coded expert), each evaluated on one metric of the records with
// an effect-size rule (docs/estimators.md, "The claims' effect-size rule"; docs/experiments.md):
//   a comparison is `better` when the difference is at least the threshold and t >= 2,
//   `worse` when it is at most -threshold and t <= -2, `no difference` when its magnitude is
//   below the threshold, and `inconclusive` otherwise. The threshold is
//   fraction x max(|expert's on-policy value|, pooled standard deviation of the two samples).
// A claim holds when every comparison it makes is better, shows "no difference" when every one
// is, did not hold when none is better, and held partly otherwise.
//
// Every comparison is a test with a one-sided p-value (experiments/statistics.hpp): a paired t
// over repetitions, a Welch t, or an F test of variances; a comparison that needs several tests
// at once (C3, C4) takes the largest of their p (intersection-union). A sweep makes many
// comparisons, so beside the raw verdict each claim has a Holm-adjusted one: a comparison that
// is better by the raw rule stays better only when its Holm-adjusted p over the claim's
// comparisons is below ClaimRule::alpha.
//
// Adding a claim is one function in claims.cpp (make its comparisons with `paired`,
// `independent` or `variance_lower`, and `count` each one) and one line in evaluate_claims.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/statistics.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"

namespace experiments {

enum class Verdict { held, partly, no_difference, not_held, not_tested };
const char* verdict_name(Verdict v);

struct ClaimRule {
  double t_threshold = 2.0;       // one-sided, about p < 0.05 at n >= 5 repetitions
  double effect_fraction = 0.05;  // of max(|expert value|, pooled sd)
  double alpha = 0.05;            // the F tests' level, and the family-wise level of the Holm verdicts
};

// One comparison of a claim: its line in `details`, its p-value (NaN: not testable) and the
// verdicts before and after Holm's adjustment.
struct ClaimComparison {
  std::size_t detail = 0;
  double p = 0.0, p_holm = 0.0;
  bool held = false, no_difference = false, held_holm = false;
};

struct ClaimResult {
  std::string id;         // "C1".."C5", "frequency", "expert"
  std::string statement;  // the claim
  std::string metric;     // the record metric it was evaluated on (summary_metrics() name)
  std::string rule;       // the statistical rule applied
  Verdict verdict = Verdict::not_tested;
  int tested = 0, held = 0, no_difference = 0;
  std::vector<std::string> details;  // one line per comparison, with the numbers
  // Holm-adjusted (see above): how many comparisons stay better, and the verdict from them.
  Verdict verdict_holm = Verdict::not_tested;
  int held_holm = 0;
  std::vector<ClaimComparison> comparisons;
};

// Every claim on `metric` ("test_value", "test_wpdis", "onpolicy_value", ...).
std::vector<ClaimResult> evaluate_claims(const std::map<CellKey, CellRecord>& records,
                                         const std::vector<ReferenceRow>& references, const std::string& metric,
                                         const ClaimRule& rule = {});

// Every pair of learners of each (rho, K, M, Q), and each learner against the expert, on one
// metric: paired differences over repetitions with t and effect size (Cohen's d of the
// differences), as a markdown table.
std::string head_to_head_markdown(const std::map<CellKey, CellRecord>& records,
                                  const std::vector<ReferenceRow>& references, const std::string& metric,
                                  const ClaimRule& rule = {});

nlohmann::json claims_json(const std::vector<ClaimResult>& claims);
// One table with a column per metric, then every claim's comparisons.
std::string claims_markdown(const std::vector<ClaimResult>& claims);

}  // namespace experiments
