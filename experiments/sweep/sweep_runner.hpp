#pragma once
// The run loop of a sweep: for every (cell, repetition) not yet recorded (or taken from
// --reuse-from folders), runs the cell (cell_runner.hpp: data, learning, evaluation) and appends
// its record; when every record is in, hands them to the report writers (report_writers.hpp).
// Single process, shards (--shard, --merge); MPI ranks are in sweep_mpi.hpp. Cells and iSEM
// slots share one thread pool; the records do not depend on its size (apart from timings).
#include <cstddef>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/thread_pool.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/report_writers.hpp"
#include "experiments/sweep/shared_runs.hpp"
#include "experiments/sweep/summary.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "models/scenario.hpp"

namespace experiments {

// One of N deterministic parts of a sweep (for job arrays): the cells whose index in
// enumerate_cells() is I modulo N, recorded in records.shard-I-of-N.jsonl.
struct Shard {
  int index = 0;
  int count = 1;
};

struct SweepOptions {
  unsigned threads = 1;
  std::optional<Shard> shard;
  // Stop starting new cells once this many new records have been written (0: no limit);
  // the cells in flight still finish. For tests of resumption.
  std::size_t stop_after = 0;
  bool figures = true;  // draw the figures with gnuplot
  // Output folders of other sweeps of the same experiment whose records of this sweep's cells
  // are taken instead of computed again (reusable_records in output_folder.hpp).
  std::vector<std::string> reuse_from;
  // How many on-policy evaluations and first PoEM runs to keep for the cells that need the same
  // one (SharedRuns; 0 keeps none). No output depends on it, only the time.
  std::size_t shared_runs = kSharedRunEntries;
  std::size_t shared_run_bytes = kSharedRunBytes;
  std::ostream* log = nullptr;  // progress and notes (nullptr: silent)
  int terminal = -1;            // progress display: -1 auto, 0 plain lines, 1 bar
};

struct SweepOutcome {
  std::size_t total = 0;           // (cell, repetition) pairs of the config
  std::size_t already_done = 0;    // found in the records at the start
  std::size_t run = 0;             // recorded by this call
  bool complete = false;           // every record is in and the outputs are written
  std::size_t onpolicy_reused = 0; // on-policy evaluations taken from another cell (SharedRuns)
  std::size_t first_runs_reused = 0;  // first PoEM runs taken from another cell (SharedRuns)
};

// Throws engine::InputError when the output folder holds a different config, std::runtime_error on
// other failures (nothing half-written is left behind). With options.shard, runs only that
// shard's cells and writes only its record file.
SweepOutcome run_sweep(const SweepConfig& config, const SweepOptions& options);

// Combines the shard record files of a sharded sweep into records.jsonl and writes the
// outputs. A missing shard, or a shard that lacks some of its records, is an error.
SweepOutcome merge_sweep(const SweepConfig& config, const SweepOptions& options);

std::string records_file(const SweepConfig& config, const std::optional<Shard>& shard);
std::vector<CellKey> shard_cells(const std::vector<CellKey>& cells, const std::optional<Shard>& shard);

class DataCache;
struct SharedRuns;

// What every way of running a sweep shares (single process, shards, MPI ranks): the loaded
// scenario, the dataset cache, the on-policy memo and the thread pool. Constructing it validates the scenario and
// claims the output folder (refusing one that holds another config).
class SweepContext {
 public:
  SweepContext(const SweepConfig& config, unsigned threads, std::size_t shared_runs = kSharedRunEntries,
               std::size_t shared_run_bytes = kSharedRunBytes);
  ~SweepContext();
  // Generates or reuses the cell's datasets, learns, evaluates; thread-safe.
  CellRecord run(const CellKey& key);
  // Collects (or loads) the datasets of these cells now, one (rho, repetition) after another,
  // each on the whole pool. Cells started afterwards find them ready; otherwise a cell that
  // needs the data another cell is collecting holds its thread idle until it is done.
  void prefetch(const std::vector<CellKey>& cells, std::ostream& log);
  // The reference-policy rows: this folder's references.json, else computed (taking the rows
  // given to reuse_references) and written there.
  std::vector<ReferenceRow> references();
  void reuse_references(const std::vector<ReferenceRow>& rows) {
    reusable_references_.insert(reusable_references_.end(), rows.begin(), rows.end());
  }
  // Writes records (sorted), summary, claims, figures, report and timings.
  void finish(const RecordStore& store, bool figures, double wall_seconds, std::size_t cells_run);
  engine::ThreadPool& pool() { return pool_; }
  const SharedRuns& shared() const { return *shared_; }
  const SweepConfig& config() const { return config_; }
  const std::string& scenario_hash() const { return hash_; }
  const models::Scenario& scenario() const { return scenario_; }

 private:
  const SweepConfig& config_;
  models::Scenario scenario_;
  std::string hash_;
  engine::ThreadPool pool_;
  std::unique_ptr<DataCache> cache_;
  std::unique_ptr<SharedRuns> shared_;
  std::vector<ReferenceRow> reusable_references_;  // from --reuse-from folders
};

}  // namespace experiments
