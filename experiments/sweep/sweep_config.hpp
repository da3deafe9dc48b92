#pragma once
// A sweep: the grid of (rho, K, M, |Q_n|, extra axes) cells, the algorithms, repetitions, seeds
// and the settings of learning and evaluation. Parsed and validated in one place, into typed
// fields (every learner's own settings, per combination of the extra axes); nothing else reads
// the JSON.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <memory>

#include <nlohmann/json.hpp>

#include "experiments/sweep/algorithms.hpp"
#include "experiments/sweep/grid_axes.hpp"
#include "learning/defaults.hpp"
#include "learning/learner.hpp"
#include "learning/learners/slot_learners.hpp"

namespace experiments {

struct SweepGrid {
  std::vector<double> rho;       // expert share of the behaviour policy, in [0, 1]
  std::vector<int> K;            // training episodes
  std::vector<int> M;            // iSEM slots (PoEM always uses learning::poem_slots = 1)
  std::vector<int> Q;            // controller nodes per agent
  // Any numeric field of a learner section or of the evaluation (grid_axes.hpp), sorted by name.
  std::vector<GridAxis> axes;
  const GridAxis* axis(const std::string& name) const;
};

struct EvaluationSettings {
  double eval_fraction = 0.25;  // |D_eval| = max(eval_min, round(fraction * K))
  int eval_min = 25;
  int test_episodes = 1000;     // |D_test|
  int onpolicy_episodes = 1000;
  int reference_episodes = 1000;  // on-policy runs of the expert and behaviour policies
  // Off-policy estimators computed on D_test for every learned controller (the estimator audit).
  std::vector<std::string> estimators{"eq1", "wis", "wpdis", "clipped"};
  int eval_episodes(int K) const;  // |D_eval| of a cell with K training episodes
};

// One figure: a metric against grid axis x ("K", "M", "Q", "rho" or an extra axis's name),
// over the rows that match the filters (an unset filter keeps every value; a filter does not
// apply to a learner the axis does not vary: PoEM's M, the baseline's Q, "mcem.epsilon" for PoEM).
struct FigureSpec {
  std::string name;  // file stem suffix: fig_<metric>_<name>
  std::string x = "K";
  std::string title;
  std::optional<double> rho;
  std::optional<int> K, M, Q;
  AxisValues where_axes;  // filters on extra axes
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
  std::vector<Algorithm> algorithms;  // in the config's order
  int repetitions = 10;
  std::uint64_t seed = 0;
  // Learn and evaluate the executed policy: Dirichlet rows over the initiation sets, every
  // estimator on the controller projected onto them (learning/valid_sets.hpp). Off: the
  // paper's raw controllers, as before this field existed.
  bool restrict_to_initiation_sets = true;
  // Every registered learner's fields, parsed once from the config's sections (learning/learner.hpp),
  // by learners() index. The settings of a learner the config does not run are its defaults
  // (with the sections the config gives).
  std::vector<std::shared_ptr<const learning::LearnerSettings>> learner_settings;
  const learning::LearnerSettings& settings_of(const learning::Learner& learner) const;
  // PoEM's and iSEM's fields (sections "poem" and "isem"), for reports.
  const learning::IsemLearnerSettings& isem() const;
  EvaluationSettings evaluation;
  // With extra axes: per combination of their values (axis_combinations order), every learner's
  // settings and the evaluation's, with the axes' values in place of the sections' own.
  // Without: one combination, the settings above.
  struct AxisSettings {
    AxisValues axes;
    std::vector<std::shared_ptr<const learning::LearnerSettings>> learner_settings;  // by learners() index
    EvaluationSettings evaluation;
  };
  std::vector<AxisSettings> axis_settings;
  // The settings of a cell whose axes are `axes` (the values that apply to it, axes_for).
  const learning::LearnerSettings& settings_of(const learning::Learner& learner, const AxisValues& axes) const;
  const learning::IsemLearnerSettings& isem(const AxisValues& axes) const;
  const EvaluationSettings& evaluation_of(const AxisValues& axes) const;
  std::vector<FigureSpec> figures;  // default: one figure against K
  nlohmann::json source;  // the exact JSON read, stored beside the results

  int eval_episodes(int K) const;
};

// Throws engine::InputError naming the file and key on any problem.
SweepConfig load_sweep_config(const std::string& file);
SweepConfig parse_sweep_config(const nlohmann::json& json, const std::string& file);

// One unit of work: a cell of the grid for one algorithm and one repetition.
struct CellKey {
  Algorithm algorithm;  // id 0: the registry's first learner (PoEM)
  double rho = 0.0;
  int K = 0;
  int M = learning::poem_slots;  // learning::poem_slots for PoEM
  int Q = 1;
  int repetition = 0;
  AxisValues axes = {};  // the extra axes that apply to the algorithm (axes_for), sorted by name
  friend bool operator==(const CellKey&, const CellKey&) = default;
};
bool operator<(const CellKey& a, const CellKey& b);
std::string to_string(const CellKey& key);

// Every (cell, repetition) of the sweep in a fixed order; PoEM cells do not vary M, and no
// algorithm varies an extra axis that does not apply to it.
std::vector<CellKey> enumerate_cells(const SweepConfig& config);

}  // namespace experiments
