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

#include "engine/io/output_path.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/progress.hpp"
#include "experiments/sweep/cell_runner.hpp"
#include "experiments/sweep/data_cache.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/references.hpp"
#include "experiments/sweep/report_writers.hpp"

namespace experiments {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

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
