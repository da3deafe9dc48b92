#include "experiments/sweep/summary.hpp"

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>
#include <tuple>

namespace experiments {

bool operator<(const GroupKey& a, const GroupKey& b) {
  return std::tie(a.rho, a.K, a.Q, a.M, a.axes, a.algorithm) < std::tie(b.rho, b.K, b.Q, b.M, b.axes, b.algorithm);
}

GroupKey group_of(const CellKey& k) { return {k.algorithm, k.rho, k.K, k.M, k.Q, k.axes}; }

std::vector<std::string> axis_names(const std::vector<GroupKey>& groups) {
  std::set<std::string> names;
  for (const GroupKey& g : groups)
    for (const AxisValue& v : g.axes) names.insert(v.name);
  return {names.begin(), names.end()};
}

std::string axis_columns(const GroupKey& g, const std::vector<std::string>& names) {
  std::ostringstream out;
  out << std::setprecision(17);
  for (const std::string& name : names) {
    out << ",";
    if (const AxisValue* v = find_axis(g.axes, name)) out << v->value;
  }
  return out.str();
}

std::vector<SummaryRow> summarize_records(const std::map<CellKey, CellRecord>& records) {
  std::map<GroupKey, std::vector<const CellMetrics*>> groups;
  for (const auto& [key, r] : records) groups[group_of(key)].push_back(&r.metrics);
  std::vector<SummaryRow> rows;
  for (const auto& [g, members] : groups) {
    SummaryRow row{g, {}};
    for (const auto& m : summary_metrics()) {
      std::vector<double> v;
      for (const CellMetrics* cm : members)
        if (const double x = m.get(*cm); !std::isnan(x)) v.push_back(x);  // undefined for this record
      row.metrics[m.name] = summarize(v);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string summary_csv(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references) {
  std::ostringstream out;
  out << std::setprecision(17);
  std::vector<GroupKey> groups;
  for (const auto& r : rows) groups.push_back(r.group);
  const std::vector<std::string> axes = axis_names(groups);
  out << "algorithm,rho,K,M,Q";
  for (const auto& name : axes) out << "," << name;
  for (const auto& m : summary_metrics()) out << "," << m.name << "_mean," << m.name << "_sd," << m.name << "_se," << m.name << "_n";
  out << "\n";
  for (const auto& r : rows) {
    out << algorithm_name(r.group.algorithm) << "," << r.group.rho << "," << r.group.K << "," << r.group.M << ","
        << r.group.Q << axis_columns(r.group, axes);
    for (const auto& m : summary_metrics()) {
      const Statistic& s = r.metrics.at(m.name);
      out << "," << s.mean << "," << s.sd << "," << s.se << "," << s.n;
    }
    out << "\n";
  }
  // Reference rows: only the on-policy columns and victims are defined for them.
  for (const auto& ref : references) {
    out << ref.policy << "," << ref.rho << ",,," << std::string(axes.size(), ',');
    for (const auto& m : summary_metrics()) {
      const std::string name = m.name;
      const Statistic* s = name == "onpolicy_value" ? &ref.onpolicy_value
                           : name == "victims_saved" ? &ref.victims_saved
                           : name == "victims_lost"  ? &ref.victims_lost
                                                     : nullptr;
      if (s)
        out << "," << s->mean << "," << s->sd << "," << s->se << "," << s->n;
      else
        out << ",,,,";
    }
    out << "\n";
  }
  return out.str();
}

nlohmann::json summary_json(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [name, s] : r.metrics) metrics[name] = to_json(s);
    nlohmann::json cell{{"algorithm", algorithm_name(r.group.algorithm)},
                        {"rho", r.group.rho},
                        {"K", r.group.K},
                        {"M", r.group.M},
                        {"Q", r.group.Q},
                        {"metrics", metrics}};
    if (!r.group.axes.empty()) cell["axes"] = axes_json(r.group.axes);
    cells.push_back(std::move(cell));
  }
  nlohmann::json refs = nlohmann::json::array();
  for (const auto& ref : references) refs.push_back(to_json(ref));
  return {{"cells", cells}, {"references", refs}};
}

}  // namespace experiments
