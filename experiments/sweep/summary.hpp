#pragma once
// Summary tables of a sweep (mean, standard deviation, standard error, n per cell, algorithm
// and metric), with the reference rows (references.hpp) below them. The claims are in
// claims.hpp.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/statistics.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/references.hpp"

namespace experiments {

// A cell of the grid without its repetition.
struct GroupKey {
  Algorithm algorithm;
  double rho = 0.0;
  int K = 0, M = 1, Q = 1;
  AxisValues axes = {};  // the extra grid axes that apply to the algorithm (grid_axes.hpp)
  friend bool operator==(const GroupKey&, const GroupKey&) = default;
};
bool operator<(const GroupKey& a, const GroupKey& b);
GroupKey group_of(const CellKey& k);
// The names of the extra axes of any of `groups`, sorted (the summary's extra columns).
std::vector<std::string> axis_names(const std::vector<GroupKey>& groups);
// ",v1,,v3" for `names`: the group's value of each, empty where it has none (CSV columns).
std::string axis_columns(const GroupKey& g, const std::vector<std::string>& names);

struct SummaryRow {
  GroupKey group;
  std::map<std::string, Statistic> metrics;  // by summary_metrics() name
};


std::vector<SummaryRow> summarize_records(const std::map<CellKey, CellRecord>& records);

std::string summary_csv(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references);
nlohmann::json summary_json(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references);

}  // namespace experiments
