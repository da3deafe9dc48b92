#pragma once
// The standard Dec-POMDP benchmark sweep (docs/dpomdp.md, "Benchmark sweep"): problems x |Q| x K
// x learners, repetitions with seeds. The learners are PoEM and iSEM, one per M (M = 1 is PoEM),
// and any other registered learner named in "learners" (learning/learner_registry.hpp, e.g.
// "frequency", "awr", "mcem"), each reading its own config sections. Every learned controller
// gets its exact value (infinite horizon and the data horizon) and its off-policy estimate on a
// held-out test set. Writes records.jsonl, summary.csv, summary.json, claims.md and report.md.
#include <cstdint>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/thread_pool.hpp"
#include "learning/learner.hpp"

namespace experiments::dpomdp {

// A value to compare the learned controllers with: the value of a known controller, or an optimum
// from the literature. Every learned controller is evaluated exactly at the reference's horizon
// and discount, so the two numbers are of the same quantity.
struct ReferenceValue {
  int nodes = 0;         // |Q_n| of the controllers the value is for; 0: any policy (an optimum)
  int horizon = 0;       // 0: infinite
  double discount = -1;  // < 0: the problem's
  double value = 0.0;
  std::string source;  // where the number comes from
};

struct SweepProblem {
  std::string name;
  std::string file;  // as written (reports show it)
  std::string path;  // where it was found: relative to the config file (experiments/scenario_files.hpp)
  double discount = 0.9;  // overrides the file's discount line
  int horizon = 20;       // steps per episode of the data
  std::vector<ReferenceValue> references;
};

struct SweepConfig {
  std::string name, description, output_dir;
  nlohmann::json raw;  // the config as read
  std::vector<SweepProblem> problems;
  std::vector<int> Q, K, M;
  int repetitions = 5;
  std::uint64_t seed = 1;
  std::size_t eval_min = 25;
  double eval_fraction = 0.25;
  std::size_t test_episodes = 1000;
  // Every learner's parsed fields, by learner name ("poem" and "isem" always; the others when named).
  std::map<std::string, std::shared_ptr<const learning::LearnerSettings>> settings;
  // The registered learners beyond PoEM and iSEM, in the registry's order (config key "learners").
  std::vector<const learning::Learner*> learners;
};

// One learner of a cell: PoEM (slots 1), iSEM with M slots, or another registered learner
// (slots 0). Learners without controller nodes run only at |Q| = 1.
struct SweepAlgorithm {
  const learning::Learner* learner = nullptr;
  int slots = 0;
  std::string name() const;   // "poem", "isem", "mcem", ...: the records' "algorithm"
  std::string label() const;  // "PoEM", "iSEM M=4", "Monte-Carlo EM (beyond the paper)", ...
};

// The learners of a (K, |Q|) cell in the order the sweep runs and records them.
std::vector<SweepAlgorithm> cell_algorithms(const SweepConfig& config, int Q);

// Strict: unknown keys, wrong types and impossible values are errors naming the file and key.
// Relative problem paths are taken from the current folder.
SweepConfig load_sweep_config(const std::string& file);

void run_sweep(const SweepConfig& config, engine::ThreadPool& pool, std::ostream& progress);

// Rewrites summary.csv/json, estimators.csv, claims.md and report.md of a finished sweep from its
// records.jsonl, running no cell: config.json in the folder must be `config`, the records must be
// exactly the config's cells, and report.md's wall-time line is kept. Throws engine::InputError
// naming the file (and line) otherwise.
void rewrite_reports(const SweepConfig& config);

}  // namespace experiments::dpomdp
