#pragma once
// A sweep: the grid of (rho, K, M, |Q_n|) cells, the algorithms, repetitions, seeds and the
// settings of learning and evaluation. Parsed and validated in one place; nothing else reads
// the JSON.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/defaults.hpp"

namespace experiments {

// The learners of a sweep. iSEM comes in one variant per selection score (docs/learning.md, "iSEM":
// the selection score): `isem` selects by the paper's eq. 1, `isem_rollouts` by simulated on-policy
// returns (not available in the paper's batch setting: the upper bound of what selection can
// do). `frequency` is the baseline of docs/estimators.md ("The frequency baseline") (the most frequent macro-action per
// observation in D_train), learned from the same data. New values go at the end: the order
// sorts records.
enum class Algorithm { poem, isem, frequency, isem_wis, isem_wpdis, isem_clipped, isem_rollouts };
const char* algorithm_name(Algorithm a);  // "poem", "isem", "frequency", "isem-wis", ...
std::optional<Algorithm> parse_algorithm(const std::string& name);
bool is_isem(Algorithm a);
// The score iSEM selects by: "eq1", "wis", "wpdis", "clipped" or "rollouts" ("" for others).
const char* selection_name(Algorithm a);
// The iSEM variant that selects by `selection` ("eq1" gives Algorithm::isem).
std::optional<Algorithm> isem_selecting_by(const std::string& selection);
// Learners that have slots (M) and controller nodes (Q): PoEM and iSEM, not the baseline.
bool has_nodes(Algorithm a);

// The x axis of a figure: which grid dimension varies.
enum class SweepAxis { K, M, Q, rho };
const char* axis_name(SweepAxis a);

struct SweepGrid {
  std::vector<double> rho;       // expert share of the behaviour policy, in [0, 1]
  std::vector<int> K;            // training episodes
  std::vector<int> M;            // iSEM slots (PoEM always uses learning::poem_slots = 1)
  std::vector<int> Q;            // controller nodes per agent
};

// PoEM's stopping rule and learning variants; the defaults are the paper's computation
// (learning/defaults.hpp, docs/learning.md "Learning variants").
struct PoemSettings {
  double tolerance = learning::defaults::tolerance;  // relative gain of the objective that stops PoEM
  int max_iterations = learning::defaults::max_iterations;
  std::string weights = learning::defaults::weights;  // paper | clipped | none
  std::optional<double> weight_clip;  // clipped only; unset: the Ionides rule
  double temper = learning::defaults::temper;  // P (or P0 of the geometric schedule)
  std::string temper_schedule = learning::defaults::temper_schedule;  // constant | geometric
  int temper_iterations = learning::defaults::temper_iterations;    // geometric only
  double prior = learning::defaults::prior;                         // MAP pseudo-episodes alpha
};

struct IsemSettings {
  // in value units (epsilon_mode "absolute"), or a fraction of |v*| ("relative")
  double epsilon = learning::defaults::epsilon;
  std::string epsilon_mode = learning::defaults::epsilon_mode;
  int t_max = learning::defaults::t_max;
  std::string select = "eq1";  // what plain "isem" in `algorithms` selects by
  // on-policy episodes per slot score, for selection by rollouts
  int rollout_episodes = learning::defaults::rollout_episodes;
};

struct EvaluationSettings {
  double eval_fraction = 0.25;  // |D_eval| = max(eval_min, round(fraction * K))
  int eval_min = 25;
  int test_episodes = 1000;     // |D_test|
  int onpolicy_episodes = 1000;
  int reference_episodes = 1000;  // on-policy runs of the expert and behaviour policies
  // Off-policy estimators computed on D_test for every learned controller (the estimator audit).
  std::vector<std::string> estimators{"eq1", "wis", "wpdis", "clipped"};
};

// One figure: a metric against grid dimension x, over the rows that match the filters
// (an unset filter keeps every value; the M filter does not apply to PoEM, whose M is 1).
struct FigureSpec {
  std::string name;  // file stem suffix: fig_<metric>_<name>
  SweepAxis x = SweepAxis::K;
  std::string title;
  std::optional<double> rho;
  std::optional<int> K, M, Q;
};

struct SweepConfig {
  std::string file;  // where it was read from
  std::string name;
  std::string description;
  std::string scenario;    // scenario JSON path as written (the stored config keeps it)
  // Where load_sweep_config found it: relative to the config file's folder or a folder above
  // it, or a built-in scenario (experiments/scenario_files.hpp). Empty after
  // parse_sweep_config alone: `scenario` is then used as it is.
  std::string scenario_file;
  const std::string& scenario_path() const { return scenario_file.empty() ? scenario : scenario_file; }
  std::string output_dir;  // results/<name> by default
  SweepGrid grid;
  std::vector<Algorithm> algorithms;
  int repetitions = 10;
  std::uint64_t seed = 0;
  // Learn and evaluate the executed policy: Dirichlet rows over the initiation sets, every
  // estimator on the controller projected onto them (learning/valid_sets.hpp). Off: the
  // paper's raw controllers, as before this field existed.
  bool restrict_to_initiation_sets = true;
  PoemSettings poem;
  IsemSettings isem;
  EvaluationSettings evaluation;
  std::vector<FigureSpec> figures;  // default: one figure against K
  nlohmann::json source;  // the exact JSON read, stored beside the results

  int eval_episodes(int K) const;
};

// Throws engine::InputError naming the file and key on any problem.
SweepConfig load_sweep_config(const std::string& file);
SweepConfig parse_sweep_config(const nlohmann::json& json, const std::string& file);

// One unit of work: a cell of the grid for one algorithm and one repetition.
struct CellKey {
  Algorithm algorithm = Algorithm::poem;
  double rho = 0.0;
  int K = 0;
  int M = learning::poem_slots;  // learning::poem_slots for PoEM
  int Q = 1;
  int repetition = 0;
  friend bool operator==(const CellKey&, const CellKey&) = default;
};
bool operator<(const CellKey& a, const CellKey& b);
std::string to_string(const CellKey& key);

// Every (cell, repetition) of the sweep in a fixed order; PoEM cells do not vary M.
std::vector<CellKey> enumerate_cells(const SweepConfig& config);

}  // namespace experiments
