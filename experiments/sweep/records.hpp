#pragma once
// The records of a sweep: one JSON line per finished (cell, repetition), appended and flushed
// as soon as it finishes, so a killed sweep resumes where it stopped. A partial last line (the
// process died mid-write) is dropped on resume; any other damage is an error.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "learning/learner.hpp"

#include "experiments/sweep/sweep_config.hpp"

namespace experiments {

// One off-policy estimate of a learned controller on D_test (learning/estimators.hpp).
// value is NaN when the estimator is undefined there (e.g. WIS with every weight 0).
struct EstimateRecord {
  double value = 0.0;
  double log_abs_value = 0.0;
  int sign = 0;
  double ess = 0.0;        // effective sample size of the weights the estimator uses
  double max_share = 0.0;  // the largest single episode's share of the total weight
};

struct CellMetrics {
  double test_value = 0.0;       // eq. 1 on D_test (off-policy, held out)
  double test_ess = 0.0;         // effective sample size of the importance weights on D_test
  double eval_value = 0.0;       // eq. 1 on D_eval (iSEM's selection set)
  double onpolicy_value = 0.0;   // mean discounted return of the learned controllers, simulated
  double onpolicy_se = 0.0;
  double victims_saved = 0.0;    // per on-policy episode
  double victims_lost = 0.0;
  int poem_iterations = 0;       // summed over every PoEM run of the cell
  int poem_runs = 0;             // PoEM runs (iSEM: initial slots + restarts)
  int isem_restarts = 0;         // slots resampled after the first iteration
  int isem_iterations = 0;
  std::vector<double> best_eval_per_iteration;
  std::map<std::string, EstimateRecord> estimates;  // by estimator name, on D_test (the audit)
  // Episodes the learner simulated (0 for batch learners; iSEM by rollouts: its slot scores).
  // Written to the record only for learners that simulate (mcem), with their learning curve;
  // for iSEM by rollouts it is derived from poem_runs (derive_simulated_episodes).
  std::uint64_t simulated_episodes = 0;
  std::vector<learning::CurvePoint> curve;
  // Timings (seconds): excluded from reproducibility comparisons.
  double collect_seconds = 0.0;
  double learn_seconds = 0.0;
  double evaluate_seconds = 0.0;
};

struct CellRecord {
  CellKey key;
  CellMetrics metrics;
};

nlohmann::json to_json(const CellRecord& r, bool with_timings = true);
// Reads a record strictly (engine::InputError naming `source`, its line and the field).
CellRecord record_from_json(const nlohmann::json& j, const engine::JsonSource& source);

// Names and getters of the summary metrics of docs/experiments.md, in table order.
// A getter returns NaN where the metric is undefined for a record (left out of its summary).
struct MetricInfo {
  const char* name;
  double (*get)(const CellMetrics&);
};
double estimate_of(const CellMetrics& m, const std::string& estimator);  // NaN when absent or undefined
const std::vector<MetricInfo>& summary_metrics();

class RecordStore {
 public:
  explicit RecordStore(std::string path);
  // Reads existing records (dropping a partial last line and truncating it from the file); a damaged line: ConfigError.
  void load();
  bool contains(const CellKey& key) const { return records_.count(key) != 0; }
  // Appends one line and flushes it to disk before returning. Thread-safe through the caller.
  void append(const CellRecord& record);
  // Adds a record in memory only (for merging); the file is written by rewrite_sorted().
  void insert(const CellRecord& record) { records_[record.key] = record; }
  const std::map<CellKey, CellRecord>& records() const { return records_; }
  // Rewrites the file in canonical (sorted) order, atomically.
  void rewrite_sorted() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<CellKey, CellRecord> records_;
};

// The complete records of a record file, read only (a partial last line is ignored, never
// truncated: the file may be another sweep's). Missing file: none. Damaged line: runtime_error.
std::map<CellKey, CellRecord> read_record_file(const std::string& path);

// Writes `text` to path via a temporary file and a rename, so readers never see half a file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace experiments
