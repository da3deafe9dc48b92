#include "experiments/sweep/sweep_runner.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include "engine/thread_pool.hpp"
#include "engine/json_input.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/progress.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/sweep/audit_report.hpp"
#include "experiments/sweep/cell_runner.hpp"
#include "experiments/sweep/claims.hpp"
#include "experiments/sweep/data_cache.hpp"
#include "experiments/sweep/figures.hpp"
#include "engine/io/output_path.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"
#include "models/policies/builtin_policies.hpp"

namespace experiments {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The expert's and the behaviour policies' on-policy values, computed once per sweep.
std::vector<ReferenceRow> reference_rows(const SweepConfig& config, const models::Scenario& scenario,
                                         const std::vector<ReferenceRow>& reusable, engine::ThreadPool& pool) {
  const fs::path path = fs::path(config.output_dir) / "references.json";
  std::vector<ReferenceRow> rows;
  if (fs::exists(path)) return read_references_file(path.string(), config);
  const std::uint64_t seed = seed_for(config, 0, SeedPurpose::reference);
  const auto episodes = static_cast<std::size_t>(config.evaluation.reference_episodes);
  auto row = [&](const std::string& policy, double rho) {
    // The same experiment (reusable_references) ran it with the same seed and episode count.
    for (const ReferenceRow& r : reusable)
      if (r.policy == policy && r.rho == rho) return r;
    const auto r = evaluate_on_policy(scenario, models::builtin_policy_factory(policy, scenario, rho), seed, episodes, pool);
    return ReferenceRow{policy, rho, r.discounted_return, r.saved, r.lost};
  };
  rows.push_back(row("expert", 1.0));
  for (double rho : config.grid.rho) rows.push_back(row("behaviour", rho));
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) out.push_back(to_json(r));
  write_file_atomically(path.string(), out.dump(2) + "\n");
  return rows;
}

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

// Where the time went: per-cell timings summed over the records (cells run concurrently, so
// the sums exceed the wall time), and the wall time of the run that completed the sweep.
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

// timings.json of a complete sweep, checked before the report reads it.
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

}  // namespace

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

SweepContext::SweepContext(const SweepConfig& config, unsigned threads, std::size_t shared_runs,
                           std::size_t shared_run_bytes)
    : config_(config),
      scenario_(models::load_scenario(config.scenario_path())),
      hash_(experiments::scenario_hash(config.scenario_path())),
      pool_(std::max(1u, threads)),
      cache_(std::make_unique<DataCache>(config_, scenario_, hash_, pool_)),
      shared_(std::make_unique<SharedRuns>(shared_runs, shared_run_bytes, pool_)) {
  // Everything that can be refused is checked before anything is written. No result may replace
  // what the sweep reads.
  engine::protect_input(config.file, "config");
  engine::protect_input(config.scenario, "scenario");
  require_victims(scenario_);
  check_sweep_memory(config_, scenario_);
  claim_output_folder(config_, hash_);
}

SweepContext::~SweepContext() = default;

void SweepContext::prefetch(const std::vector<CellKey>& cells, std::ostream& log) {
  std::vector<std::pair<double, int>> pairs;  // (rho, repetition), in the cells' order
  for (const CellKey& c : cells)
    if (std::find(pairs.begin(), pairs.end(), std::make_pair(c.rho, c.repetition)) == pairs.end())
      pairs.emplace_back(c.rho, c.repetition);
  if (!pairs.empty())
    log << config_.name << ": collecting or loading the datasets of " << pairs.size()
        << " (rho, repetition) pairs before the cells start\n";
  for (const auto& [rho, repetition] : pairs) cache_->get(rho, repetition);
}

CellRecord SweepContext::run(const CellKey& key) { return run_cell(config_, key, scenario_, *cache_, *shared_, pool_); }

std::vector<ReferenceRow> SweepContext::references() { return reference_rows(config_, scenario_, reusable_references_, pool_); }

void SweepContext::finish(const RecordStore& store, bool figures, double wall_seconds, std::size_t cells_run) {
  const auto refs = references();
  // A rerun of a complete sweep only redraws the outputs: keep the timings of the real run.
  const fs::path timings = fs::path(config_.output_dir) / "timings.json";
  const nlohmann::json times = cells_run == 0 && fs::exists(timings)
                                   ? read_timings_file(timings)
                                   : timings_json(store, wall_seconds, cells_run, pool_.size());
  write_outputs(config_, store, refs, figures, times);
}

std::string records_file(const SweepConfig& config, const std::optional<Shard>& shard) {
  const fs::path dir(config.output_dir);
  if (!shard) return (dir / "records.jsonl").string();
  return (dir / ("records.shard-" + std::to_string(shard->index) + "-of-" + std::to_string(shard->count) + ".jsonl"))
      .string();
}

std::vector<CellKey> shard_cells(const std::vector<CellKey>& cells, const std::optional<Shard>& shard) {
  if (!shard) return cells;
  std::vector<CellKey> mine;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (i % static_cast<std::size_t>(shard->count) == static_cast<std::size_t>(shard->index)) mine.push_back(cells[i]);
  return mine;
}

SweepOutcome run_sweep(const SweepConfig& config, const SweepOptions& options) {
  const auto started = Clock::now();
  if (options.shard && !(options.shard->count >= 1 && options.shard->index >= 0 && options.shard->index < options.shard->count))
    throw std::invalid_argument("shard " + std::to_string(options.shard->index) + "/" +
                                std::to_string(options.shard->count) + ": expected 0 <= I < N");
  for (const auto& other : options.reuse_from)
    for (const char* f : {"records.jsonl", "references.json", "experiment.json"})
      engine::protect_input(fs::path(other) / f, "--reuse-from");
  SweepContext context(config, options.threads, options.shared_runs, options.shared_run_bytes);  // validates, then claims the folder
  // One lock per folder: shards share it, a full sweep holds it alone; each record file has its own.
  if (options.log)
    for (const std::string& w : scenario_warnings(context.scenario())) *options.log << "warning: " << w << "\n";
  const FolderLock folder_lock(fs::path(config.output_dir) / "sweep.lock", options.shard.has_value());
  const FolderLock lock(records_file(config, options.shard) + ".lock");
  remove_stale_temporaries(config.output_dir);

  RecordStore store(records_file(config, options.shard));
  check_records_file(store.path(), enumerate_cells(config));
  store.load();
  const auto cells = shard_cells(enumerate_cells(config), options.shard);
  // Records of the same cells computed by other sweeps of the same experiment.
  std::size_t reused = 0;
  for (const auto& other : options.reuse_from)
    for (const auto& [key, record] : reusable_records(config, context.scenario_hash(), other))
      if (std::find(cells.begin(), cells.end(), key) != cells.end() && !store.contains(key)) {
        store.append(record);
        ++reused;
      }
  for (const auto& other : options.reuse_from) context.reuse_references(reusable_references(config, context.scenario_hash(), other));
  if (!options.reuse_from.empty() && options.log)
    *options.log << config.name << ": " << reused << " records taken from --reuse-from folders\n";
  // Cells whose record is another cell's of this run (same_record_as) are copied after it ran.
  std::vector<CellKey> pending, copies;
  const std::set<CellKey> mine(cells.begin(), cells.end());
  for (const auto& c : cells) {
    if (store.contains(c)) continue;
    const auto source = same_record_as(config, c);
    (source && mine.count(*source) ? copies : pending).push_back(c);
  }
  SweepOutcome outcome;
  outcome.total = cells.size();
  outcome.already_done = cells.size() - pending.size() - copies.size();

  std::ostringstream sink;
  std::ostream& log = options.log ? *options.log : sink;
  std::mutex store_mutex;
  std::atomic<std::size_t> written{0};
  std::atomic<bool> stop{false};
  context.prefetch(pending, log);
  {
    Progress progress(config.name + " cells", cells.size(), log, options.log ? options.terminal : 0);
    progress.update(outcome.already_done);
    context.pool().parallel_for(pending.size(), [&](std::size_t i) {
      if (stop.load()) return;
      const CellRecord record = context.run(pending[i]);
      std::lock_guard lock(store_mutex);
      store.append(record);
      const std::size_t n = written.fetch_add(1) + 1;
      if (options.stop_after && n >= options.stop_after) stop = true;
      progress.add();
    });
    for (const auto& c : copies) {
      if (stop.load()) break;
      store.append(alias_record(store.records().at(*same_record_as(config, c)), c));
      const std::size_t n = written.fetch_add(1) + 1;
      if (options.stop_after && n >= options.stop_after) stop = true;
      progress.add();
    }
  }
  outcome.run = written.load();
  outcome.onpolicy_reused = context.shared().onpolicy.reused();
  outcome.first_runs_reused = context.shared().first_run.reused();
  if (options.log && outcome.run > 0)
    *options.log << config.name << ": taken from other cells of this run: " << outcome.onpolicy_reused
                 << " on-policy evaluations (the same controller), " << outcome.first_runs_reused
                 << " first PoEM runs (the same start)\n";
  const bool all_in = store.records().size() >= cells.size();
  // A shard writes only its records; `merge_sweep` writes the outputs.
  outcome.complete = all_in && !options.shard;
  if (outcome.complete) context.finish(store, options.figures, seconds_since(started), outcome.run);
  return outcome;
}

SweepOutcome merge_sweep(const SweepConfig& config, const SweepOptions& options) {
  const auto started = Clock::now();
  const fs::path dir(config.output_dir);
  // The shard files present, and the shard count they agree on.
  int count = 0;
  std::vector<int> present;
  if (fs::exists(dir))
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      int i = 0, n = 0;
      char tail[8] = {0};
      if (std::sscanf(name.c_str(), "records.shard-%d-of-%d.jsonl%7s", &i, &n, tail) == 2 && tail[0] == 0) {
        if (count != 0 && n != count)
          throw std::runtime_error(config.output_dir + ": shard files of different counts (" + std::to_string(count) +
                                   " and " + std::to_string(n) + ")");
        count = n;
        present.push_back(i);
      }
    }
  if (count == 0) throw std::runtime_error(config.output_dir + ": no shard record files (records.shard-I-of-N.jsonl) to merge");
  std::sort(present.begin(), present.end());
  for (int i = 0; i < count; ++i)
    if (!std::binary_search(present.begin(), present.end(), i))
      throw std::runtime_error(config.output_dir + ": shard " + std::to_string(i) + "/" + std::to_string(count) +
                               " is missing (" + records_file(config, Shard{i, count}) + ")");

  SweepContext context(config, options.threads, options.shared_runs, options.shared_run_bytes);
  const FolderLock folder_lock(dir / "sweep.lock");
  const FolderLock lock(records_file(config, std::nullopt) + ".lock");
  const auto cells = enumerate_cells(config);
  RecordStore merged(records_file(config, std::nullopt));
  for (int i = 0; i < count; ++i) {
    RecordStore shard(records_file(config, Shard{i, count}));
    check_records_file(shard.path(), cells);
    shard.load();
    std::size_t missing = 0;
    for (const auto& c : shard_cells(cells, Shard{i, count})) {
      const auto it = shard.records().find(c);
      if (it == shard.records().end()) {
        ++missing;
        continue;
      }
      merged.insert(it->second);
    }
    if (missing)
      throw std::runtime_error(shard.path() + ": shard " + std::to_string(i) + "/" + std::to_string(count) + " lacks " +
                               std::to_string(missing) + " of its records; rerun it with --shard " + std::to_string(i) +
                               "/" + std::to_string(count));
  }
  SweepOutcome outcome;
  outcome.total = cells.size();
  outcome.already_done = merged.records().size();
  outcome.complete = true;
  context.finish(merged, options.figures, seconds_since(started), 0);
  return outcome;
}

}  // namespace experiments
