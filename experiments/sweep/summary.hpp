#pragma once
// Summary tables of a sweep (mean, standard deviation, standard error, n per cell, algorithm
// and metric), the reference rows of the expert and behaviour policies, and the paper's
// claims C1-C5 evaluated on them with a stated statistical rule.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/statistics.hpp"
#include "experiments/sweep/records.hpp"

namespace experiments {

// A cell of the grid without its repetition.
struct GroupKey {
  Algorithm algorithm = Algorithm::poem;
  double rho = 0.0;
  int K = 0, M = 1, Q = 1;
  friend bool operator==(const GroupKey&, const GroupKey&) = default;
};
bool operator<(const GroupKey& a, const GroupKey& b);
GroupKey group_of(const CellKey& k);

struct SummaryRow {
  GroupKey group;
  std::map<std::string, Statistic> metrics;  // by summary_metrics() name
};

// On-policy values of the hand-coded expert and of the behaviour policy at each rho, and the
// behaviour policy's own value on D_test (its mean discounted return).
struct ReferenceRow {
  std::string policy;  // "expert" or "behaviour"
  double rho = 1.0;    // the behaviour policy's rho (1 for the expert)
  Statistic onpolicy_value;
  Statistic victims_saved;
  Statistic victims_lost;
};

std::vector<SummaryRow> summarize_records(const std::map<CellKey, CellRecord>& records);

std::string summary_csv(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references);
nlohmann::json summary_json(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references);

enum class Verdict { held, partly, not_held, not_tested };
const char* verdict_name(Verdict v);

struct ClaimResult {
  std::string id;         // "C1".."C5", "expert"
  std::string statement;  // the paper's claim
  std::string rule;       // the statistical rule applied
  Verdict verdict = Verdict::not_tested;
  int tested = 0, held = 0;
  std::vector<std::string> details;  // one line per comparison, with the numbers
};

// Welch's t of mean(b) - mean(a).
double welch_t(const Statistic& a, const Statistic& b);

std::vector<ClaimResult> evaluate_claims(const std::map<CellKey, CellRecord>& records,
                                         const std::vector<ReferenceRow>& references);
nlohmann::json claims_json(const std::vector<ClaimResult>& claims);
std::string claims_markdown(const std::vector<ClaimResult>& claims);

}  // namespace experiments
