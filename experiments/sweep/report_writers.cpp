#include "experiments/sweep/report_writers.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include "engine/json_input.hpp"
#include "experiments/sweep/audit_report.hpp"
#include "experiments/sweep/cell_runner.hpp"
#include "experiments/sweep/claims.hpp"
#include "experiments/sweep/figures.hpp"
#include "experiments/sweep/summary.hpp"

namespace experiments {

namespace fs = std::filesystem;

namespace {

std::string report_markdown(const SweepConfig& config, const std::vector<ReferenceRow>& refs,
                            const std::vector<ClaimResult>& claims, const SweepAudit& audit) {
  std::ostringstream out;
  out << "# " << config.name << "\n\n" << (config.description.empty() ? "" : config.description + "\n\n");
  out << "Produced by macdec " << MACDEC_VERSION << " from `config.json`. Settings: repetitions "
      << config.repetitions << ", seed " << config.seed << ", PoEM tolerance " << config.isem().poem.tolerance
      << " / max " << config.isem().poem.max_iterations << " iterations, iSEM epsilon " << config.isem().epsilon
      << ", T_max " << config.isem().t_max << ", |D_eval| = max(" << config.evaluation.eval_min << ", " << config.evaluation.eval_fraction
      << " K), |D_test| = " << config.evaluation.test_episodes << ", on-policy episodes "
      << config.evaluation.onpolicy_episodes << ", epsilon mode "
      << learning::epsilon_mode_name(config.isem().epsilon_mode)
      << ", rollout episodes per iSEM slot score (selection by rollouts) " << config.isem().rollout_episodes
      << ", restricted to the initiation sets: " << (config.restrict_to_initiation_sets ? "yes" : "no")
      << ". iSEM selecting by rollouts uses the simulator, which the paper's batch setting does not have: it is the "
         "upper bound of what iSEM's selection can do when it can see.\n\n";
  if (!config.grid.axes.empty()) {
    out << "Grid axes beyond rho, K, M and Q (each applies to the learners that read its section; an evaluation "
           "axis to all):";
    for (const GridAxis& axis : config.grid.axes) {
      out << " " << axis.name << " (";
      for (std::size_t i = 0; i < axis.values.size(); ++i) out << (i ? ", " : "") << engine::format_number(axis.values[i]);
      out << ")";
    }
    // The settings line above shows the sections' values; a cell runs with its axis value instead.
    out << ". An axis's values replace that field's setting above in every cell it applies to.\n\n";
  }
  for (const auto& spec : config.figures)
    out << "![" << spec.title << "](fig_test_value_" << spec.name << ".png)\n![" << spec.title
        << " (on-policy)](fig_onpolicy_value_" << spec.name << ".png)\n\n";
  out << "## Reference policies (on-policy, " << config.evaluation.reference_episodes << " episodes)\n\n";
  out << "| policy | rho | discounted return | victims saved | victims lost |\n|---|---|---|---|---|\n";
  for (const auto& r : refs)
    out << "| " << r.policy << " | " << r.rho << " | " << r.onpolicy_value.mean << " +- " << r.onpolicy_value.se << " | "
        << r.victims_saved.mean << " | " << r.victims_lost.mean << " |\n";
  out << "\n## Estimator audit (estimates on D_test against the on-policy truth)\n\n" << audit_markdown(audit)
      << "\n![estimator audit](fig_estimator_audit.png)\n";
  out << "\n## Claims\n\n" << claims_markdown(claims);
  return out.str();
}

}  // namespace

nlohmann::json timings_json(const RecordStore& store, double wall_seconds, std::size_t cells_run, unsigned threads) {
  double collect = 0.0, learn = 0.0, evaluate = 0.0;
  for (const auto& [key, r] : store.records()) {
    learn += r.metrics.learn_seconds;
    evaluate += r.metrics.evaluate_seconds;
  }
  // Collection is shared by the cells of a (rho, repetition): count it once per pair.
  std::map<std::pair<double, int>, double> per_data;
  for (const auto& [key, r] : store.records())
    per_data[{key.rho, key.repetition}] = std::max(per_data[{key.rho, key.repetition}], r.metrics.collect_seconds);
  for (const auto& [k, v] : per_data) collect += v;
  return {{"note", "seconds; per-cell sums over all records (cells run concurrently), wall time of the last run"},
          {"collect_seconds", collect},
          {"learn_seconds", learn},
          {"evaluate_seconds", evaluate},
          {"last_run_wall_seconds", wall_seconds},
          {"last_run_cells", cells_run},
          {"last_run_threads", threads}};
}

nlohmann::json read_timings_file(const fs::path& path) {
  nlohmann::json doc = engine::read_json_file(path);
  const engine::JsonSource source{path.string()};
  const engine::JsonObject t(doc, source);
  t.only({"note", "collect_seconds", "learn_seconds", "evaluate_seconds", "last_run_wall_seconds", "last_run_cells",
          "last_run_threads"});
  for (const char* key : {"collect_seconds", "learn_seconds", "evaluate_seconds", "last_run_wall_seconds"})
    t.number(key, 0.0, 1e300);
  t.integer("last_run_cells", 0, INT64_MAX);
  t.integer("last_run_threads", 0, UINT32_MAX);
  return doc;
}

void write_outputs(const SweepConfig& config, const RecordStore& store, const std::vector<ReferenceRow>& refs,
                   bool figures, const nlohmann::json& timings) {
  const std::string dir = config.output_dir;
  write_file_atomically(dir + "/timings.json", timings.dump(2) + "\n");
  store.rewrite_sorted();
  const std::map<CellKey, CellRecord> records = with_simulated_episodes(config, store.records());
  const auto rows = summarize_records(records);
  write_file_atomically(dir + "/summary.csv", summary_csv(rows, refs));
  write_file_atomically(dir + "/summary.json", summary_json(rows, refs).dump(2) + "\n");
  // The audit says which estimator ranks the learned controllers best; the claims are then
  // evaluated on the paper's eq. 1, on that estimator and on the on-policy value side by side.
  const SweepAudit audit = estimator_audit(records, config.evaluation.estimators);
  write_file_atomically(dir + "/estimator_audit.csv", audit_csv(audit));
  write_file_atomically(dir + "/estimator_audit.json", audit_json(audit).dump(2) + "\n");
  std::vector<std::string> metrics{"test_value"};
  if (!audit.best_estimator.empty() && audit.best_estimator != "eq1") metrics.push_back("test_" + audit.best_estimator);
  metrics.push_back("onpolicy_value");
  std::vector<ClaimResult> claims;
  for (const auto& metric : metrics)
    for (auto& c : evaluate_claims(records, refs, metric)) claims.push_back(std::move(c));
  write_file_atomically(dir + "/claims.json", claims_json(claims).dump(2) + "\n");
  std::string claims_text = claims_markdown(claims);
  claims_text += "## Head to head, on-policy (the truth)\n\n" + head_to_head_markdown(records, refs, "onpolicy_value") +
                 "\n## Head to head, test value (eq. 1)\n\n" + head_to_head_markdown(records, refs, "test_value");
  write_file_atomically(dir + "/claims.md", claims_text);
  if (figures)
    for (const auto& spec : config.figures) {
      draw_figure(rows, refs, spec, "test_value", dir, "fig_test_value_" + spec.name);
      FigureSpec on = spec;
      // The configs name the panel by the paper's metric ("test value"); this panel is the truth.
      if (const auto at = on.title.find("test value"); at != std::string::npos)
        on.title.replace(at, std::string("test value").size(), "on-policy value");
      else
        on.title += " (on-policy)";
      draw_figure(rows, refs, on, "onpolicy_value", dir, "fig_onpolicy_value_" + spec.name);
    }
  if (figures && !audit.points.empty()) draw_audit_figure(audit, dir, "fig_estimator_audit");
  if (figures) draw_curve_figure(records, refs, dir, "fig_learning_curve");
  std::ostringstream time;
  time << "## Where the time went\n\nSummed over cells (they run concurrently): collection "
       << timings.at("collect_seconds").get<double>() << " s, learning " << timings.at("learn_seconds").get<double>()
       << " s, evaluation " << timings.at("evaluate_seconds").get<double>() << " s. Wall time of the run that completed "
       << "the sweep: " << timings.at("last_run_wall_seconds").get<double>() << " s for "
       << timings.at("last_run_cells").get<std::size_t>() << " cells on " << timings.at("last_run_threads").get<unsigned>()
       << " threads.\n";
  write_file_atomically(dir + "/report.md", report_markdown(config, refs, claims, audit) + time.str());
}

std::vector<std::string> sweep_output_files(const SweepConfig& config) {
  std::vector<std::string> files{"config.json", "version.json", "records.jsonl", "references.json", "summary.csv",
                                 "summary.json", "claims.json", "claims.md", "report.md", "timings.json"};
  for (const char* f : {"estimator_audit.csv", "estimator_audit.json"}) files.push_back(f);
  for (const char* ext : {".png", ".svg", ".gp", ".dat"}) files.push_back(std::string("fig_estimator_audit") + ext);
  if (std::any_of(config.algorithms.begin(), config.algorithms.end(),
                  [](Algorithm a) { return learner_of(a).needs_simulator(); }))
    for (const char* ext : {".png", ".svg", ".gp", ".dat"}) files.push_back(std::string("fig_learning_curve") + ext);
  for (const auto& spec : config.figures)
    for (const char* metric : {"test_value", "onpolicy_value"})
      for (const char* ext : {".png", ".svg", ".gp", ".dat"})
        files.push_back(std::string("fig_") + metric + "_" + spec.name + ext);
  return files;
}

}  // namespace experiments
