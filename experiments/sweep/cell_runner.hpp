#pragma once
// One (cell, repetition) of a sweep: takes the repetition's datasets, learns with the cell's
// registered learner and its settings at the cell's grid axes, evaluates the executed controller
// off-policy on D_test with every configured estimator, and on-policy in the simulator.
// Thread-safe.
#include <map>
#include <optional>

#include "engine/thread_pool.hpp"
#include "experiments/sweep/data_cache.hpp"
#include "experiments/sweep/shared_runs.hpp"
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

// The records with every learner's simulated episodes filled in: a simulating learner's record
// holds them; iSEM selecting by rollouts simulated rollout_episodes per PoEM run (its slot
// scores), which its record implies; batch learners simulated none.
std::map<CellKey, CellRecord> with_simulated_episodes(const SweepConfig& config, const std::map<CellKey, CellRecord>& records);

CellRecord run_cell(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario, DataCache& cache,
                    SharedRuns& shared, engine::ThreadPool& pool);

}  // namespace experiments
