#pragma once
#include <map>
#include <optional>
// One (cell, repetition) of a sweep: takes the repetition's datasets, learns (PoEM, an iSEM
// variant, or the frequency baseline), evaluates the executed controller off-policy on D_test
// with every configured estimator, and on-policy in the simulator. Thread-safe.
#include "engine/thread_pool.hpp"
#include "experiments/sweep/data_cache.hpp"
#include "experiments/sweep/on_policy_memo.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "learning/poem.hpp"
#include "models/scenario.hpp"

namespace experiments {

// The cell whose record this cell's equals, when the sweep runs both: iSEM with eq. 1 selection
// and M = 1 is PoEM (the same start, the same run, the same score), so its record is the PoEM
// cell's under its own key. Run the PoEM cell and copy (alias_record). tests/experiments checks
// the copy against running the cell.
std::optional<CellKey> same_record_as(const SweepConfig& config, const CellKey& key);
// `source`'s record under `key` (metrics and timings as they are: the same work).
CellRecord alias_record(const CellRecord& source, const CellKey& key);

// The first PoEM run of a (rho, repetition, K, |Q_n|, PoEM's axes): slot 0 of iSEM's iteration 1
// starts from the same sample in PoEM and in every iSEM cell of it. `axes` are the extra axes
// that apply to PoEM (its own fields and the evaluation's): an iSEM-only axis shares the run.
struct FirstRunKey {
  std::uint64_t digest = 0;  // of the rest
  double rho = 0.0;
  int repetition = 0, K = 0, Q = 0;
  AxisValues axes;
  FirstRunKey(double rho, int repetition, int K, int Q, AxisValues axes = {});
  bool operator==(const FirstRunKey&) const = default;
};

// What the cells of one sweep run share besides their data: the on-policy evaluation of a
// controller that another cell learned too, and the first PoEM run. No output depends on them,
// only the time (tests/experiments/test_shared_runs.cpp).
// Each kind keeps at most `max_entries` entries and `max_bytes` bytes (SweepOptions).
// A cell waiting for an entry another cell computes helps `pool` meanwhile.
struct SharedRuns {
  SharedRuns(std::size_t max_entries, std::size_t max_bytes, engine::ThreadPool& pool)
      : onpolicy(max_entries, max_bytes, &pool), first_run(max_entries, max_bytes, &pool) {}
  OnPolicyMemo onpolicy;
  ResultMemo<FirstRunKey, learning::PoemResult> first_run;
};

// The records with every learner's simulated episodes filled in: a simulating learner's record
// holds them; iSEM selecting by rollouts simulated rollout_episodes per PoEM run (its slot
// scores), which its record implies; batch learners simulated none.
std::map<CellKey, CellRecord> with_simulated_episodes(const SweepConfig& config, const std::map<CellKey, CellRecord>& records);

CellRecord run_cell(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario, DataCache& cache,
                    SharedRuns& shared, engine::ThreadPool& pool);

}  // namespace experiments
