#include "experiments/sweep/audit_report.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

#include "engine/gnuplot_text.hpp"
#include "experiments/sweep/figures.hpp"

namespace experiments {

namespace {

EstimatorAudit stats_of(const std::vector<const AuditPoint*>& points) {
  std::vector<double> estimates, truths;
  for (const AuditPoint* p : points) {
    estimates.push_back(p->estimate);
    truths.push_back(p->truth);
  }
  return audit_estimator(estimates, truths);
}

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
nlohmann::json number(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

std::string text(const std::optional<double>& x, int precision = 4) {
  if (!x) return "n/a";
  std::ostringstream s;
  s << std::setprecision(precision) << *x;
  return s.str();
}

}  // namespace

SweepAudit estimator_audit(const std::map<CellKey, CellRecord>& records, const std::vector<std::string>& estimators) {
  SweepAudit audit;
  audit.estimators = estimators;
  for (const auto& name : estimators)
    for (const auto& [key, r] : records) {
      const auto it = r.metrics.estimates.find(name);
      if (it == r.metrics.estimates.end()) continue;
      audit.points.push_back({key, name, it->second.value, r.metrics.onpolicy_value, r.metrics.onpolicy_se});
    }
  double best = -2.0;
  for (const auto& name : estimators) {
    std::vector<const AuditPoint*> all;
    std::map<GroupKey, std::vector<const AuditPoint*>> groups;
    for (const auto& p : audit.points)
      if (p.estimator == name) {
        all.push_back(&p);
        groups[group_of(p.key)].push_back(&p);
      }
    if (all.empty()) continue;
    AuditRow overall{name, true, {}, stats_of(all)};
    if (overall.stats.spearman && *overall.stats.spearman > best) {
      best = *overall.stats.spearman;
      audit.best_estimator = name;
    }
    audit.rows.push_back(overall);
    WithinGroups within;
    double spearman = 0.0, kendall = 0.0;
    for (const auto& [g, members] : groups) {
      const AuditRow row{name, false, g, stats_of(members)};
      if (row.stats.spearman && row.stats.kendall_tau_b) {
        ++within.groups;
        spearman += *row.stats.spearman;
        kendall += *row.stats.kendall_tau_b;
      }
      audit.rows.push_back(row);
    }
    if (within.groups > 0) {
      within.spearman = spearman / static_cast<double>(within.groups);
      within.kendall = kendall / static_cast<double>(within.groups);
    }
    audit.within[name] = within;
  }
  return audit;
}

std::string audit_csv(const SweepAudit& audit) {
  std::ostringstream out;
  out << std::setprecision(17);
  std::vector<GroupKey> groups;
  for (const auto& r : audit.rows)
    if (!r.overall) groups.push_back(r.group);
  const std::vector<std::string> axes = axis_names(groups);
  out << "estimator,scope,algorithm,rho,K,M,Q";
  for (const auto& name : axes) out << "," << name;
  out << ",controllers,undefined,bias,rmse,spearman,kendall,regret_at_1\n";
  auto cell = [&](const std::optional<double>& x) -> std::ostream& { return x ? out << *x : out; };
  for (const auto& r : audit.rows) {
    out << r.estimator << "," << (r.overall ? "all" : "group") << ",";
    if (r.overall)
      out << ",,,,," << std::string(axes.size(), ',');
    else
      out << algorithm_name(r.group.algorithm) << "," << r.group.rho << "," << r.group.K << "," << r.group.M << ","
          << r.group.Q << axis_columns(r.group, axes) << ",";
    out << r.stats.controllers << "," << r.stats.unusable << ",";
    cell(r.stats.bias) << ",";
    cell(r.stats.rmse) << ",";
    cell(r.stats.spearman) << ",";
    cell(r.stats.kendall_tau_b) << ",";
    cell(r.stats.regret_at_1) << "\n";
  }
  return out.str();
}

nlohmann::json audit_json(const SweepAudit& audit) {
  nlohmann::json rows = nlohmann::json::array(), points = nlohmann::json::array();
  for (const auto& r : audit.rows) {
    nlohmann::json j{{"estimator", r.estimator},
                     {"scope", r.overall ? "all" : "group"},
                     {"controllers", r.stats.controllers},
                     {"undefined", r.stats.unusable},
                     {"bias", number(r.stats.bias)},
                     {"rmse", number(r.stats.rmse)},
                     {"spearman", number(r.stats.spearman)},
                     {"kendall", number(r.stats.kendall_tau_b)},
                     {"regret_at_1", number(r.stats.regret_at_1)}};
    if (!r.overall) {
      j["group"] = {{"algorithm", algorithm_name(r.group.algorithm)}, {"rho", r.group.rho}, {"K", r.group.K},
                    {"M", r.group.M}, {"Q", r.group.Q}};
      if (!r.group.axes.empty()) j["group"]["axes"] = axes_json(r.group.axes);
    }
    rows.push_back(std::move(j));
  }
  nlohmann::json within = nlohmann::json::object();
  for (const auto& [name, w] : audit.within)
    within[name] = {{"groups", w.groups}, {"mean_spearman", number(w.spearman)}, {"mean_kendall", number(w.kendall)}};
  for (const auto& p : audit.points)
    points.push_back({{"estimator", p.estimator}, {"cell", to_string(p.key)}, {"estimate", number(p.estimate)},
                      {"truth", p.truth}, {"truth_se", p.truth_se}});
  return {{"note", "truth: on-policy value of the learned controller; estimates on D_test of the executed controller"},
          {"best_estimator", audit.best_estimator},
          {"rows", rows},
          {"within_groups", within},
          {"points", points}};
}

std::string audit_markdown(const SweepAudit& audit) {
  std::ostringstream out;
  out << "| estimator | controllers | undefined | bias | RMSE | Spearman | Kendall | regret@1 | mean Spearman within groups (groups) |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : audit.rows)
    if (r.overall) {
      const auto w = audit.within.find(r.estimator);
      out << "| " << r.estimator << " | " << r.stats.controllers << " | " << r.stats.unusable << " | "
          << text(r.stats.bias) << " | " << text(r.stats.rmse) << " | " << text(r.stats.spearman, 3) << " | "
          << text(r.stats.kendall_tau_b, 3) << " | " << text(r.stats.regret_at_1) << " | "
          << (w == audit.within.end() ? "n/a" : text(w->second.spearman, 3) + " (" + std::to_string(w->second.groups) + ")")
          << " |\n";
    }
  out << "\nOverall: over every learned controller of the sweep (the differences between learners and data sizes "
         "dominate). Within groups: the rank correlation among the repetitions of one learner in one cell, averaged "
         "over the groups where it is defined. Undefined estimates (e.g. WIS when every episode weight is 0) are "
         "left out of both.\n";
  out << "\nBest-ranked estimator (highest Spearman): " << (audit.best_estimator.empty() ? "none" : audit.best_estimator)
      << ".\n";
  return out.str();
}

void draw_audit_figure(const SweepAudit& audit, const std::string& dir, const std::string& stem) {
  std::ostringstream data;
  data << std::setprecision(10);
  std::vector<std::string> shown;
  for (const auto& name : audit.estimators) {
    std::ostringstream block;
    block << std::setprecision(10) << "# " << engine::gnuplot_comment(name) << ": on-policy value, estimate\n";
    std::size_t n = 0;
    for (const auto& p : audit.points)
      if (p.estimator == name && std::isfinite(p.estimate)) {
        block << p.truth << " " << p.estimate << "\n";
        ++n;
      }
    if (n == 0) continue;
    data << block.str() << "\n\n";
    shown.push_back(name);
  }
  write_file_atomically(dir + "/" + stem + ".dat", data.str());
  std::map<std::string, const AuditRow*> overall;
  for (const auto& r : audit.rows)
    if (r.overall) overall[r.estimator] = &r;
  std::ostringstream gp;
  gp << "# Regenerate with: gnuplot " << engine::gnuplot_comment(stem) << ".gp (run inside this folder)\n";
  const std::size_t panels = std::max<std::size_t>(1, shown.size());
  gp << "set terminal pngcairo size " << 450 * panels << ",450 noenhanced\nset output " << engine::gnuplot_string(stem + ".png") << "\n";
  std::ostringstream body;
  body << "set multiplot layout 1," << panels << " title 'Estimates on D_test against the on-policy truth'\n";
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const AuditRow* r = overall.count(shown[i]) ? overall[shown[i]] : nullptr;
    body << "set title " << engine::gnuplot_string(shown[i] + ": Spearman " + (r ? text(r->stats.spearman, 3) : "n/a")) << "\n"
         << "set xlabel 'on-policy value (truth)'\nset ylabel 'estimate'\nset grid\nunset key\n"
         << "plot " << engine::gnuplot_string(stem + ".dat") << " index " << i << " using 1:2 with points pt 7 ps 0.6\n";
  }
  if (shown.empty()) body << "set title 'no defined estimate'\nplot 0 notitle\n";
  body << "unset multiplot\n";
  gp << body.str();
  gp << "set terminal svg size " << 450 * panels << ",450 dynamic noenhanced\nset output " << engine::gnuplot_string(stem + ".svg") << "\n"
     << body.str() << "unset output\n";
  write_file_atomically(dir + "/" + stem + ".gp", gp.str());
  run_gnuplot(dir, stem);
}

}  // namespace experiments
