#pragma once
// Learners as an extension point (docs/learning.md, "Learners"). A learner is one registered
// unit: a name, what it needs (controller nodes, iSEM-style slots, a simulator), the config
// sections and fields it reads, and a run. The sweep, `macdec learn`, the figures, the claims,
// the Dec-POMDP sweep and the Python bindings take learners from learners()
// (learning/learner_registry.hpp); adding one is its own files plus one line in
// learner_registry.cpp.
//
// A learner reads its fields from named JSON sections: in a sweep config, the top-level objects
// of those names ("poem", "isem", "awr", ...); on the command line, `--set SECTION.FIELD=VALUE`
// (and the older named options of `macdec learn`). Fields are parsed and validated once, into
// the learner's own typed settings, before any work.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/learning_data.hpp"
#include "learning/poem.hpp"

namespace learning {

class EpisodeSource;  // learning/episode_source.hpp: an environment that runs controllers

// One config field of a learner, for help texts, error messages, the CLI and the bindings.
struct LearnerField {
  enum class Kind { number, integer, boolean, text };
  std::string section;  // the config section that holds it ("poem", "isem", "awr", ...)
  std::string name;     // its key in that section
  Kind kind = Kind::number;
  std::string default_text;  // as the docs show it: "1", "true", "paper", "unset"
  std::string help;
  std::string key() const { return section + "." + name; }
};

// A learner's parsed, validated fields: each learner has its own type behind this base.
struct LearnerSettings {
  virtual ~LearnerSettings() = default;
  // The fields as JSON (every field, defaults included), for logs.
  virtual nlohmann::json to_json() const = 0;
};

// The sections a learner parses: a section absent from the config is nullptr (all defaults).
using SectionLookup = std::function<const engine::JsonObject*(std::string_view section)>;

// A slot's simulated on-policy score: the mean discounted return of `episodes` episodes of the
// controller from master seed `seed` (the environment's own on-policy evaluation).
using RolloutReturn = std::function<double(const JointController& controller, std::uint64_t seed, std::size_t episodes)>;

// The seeds of one run, each for one purpose, so that no two purposes share a stream.
struct LearnerSeeds {
  std::uint64_t learning = 0;    // Dirichlet samples of the starts (iSEM's slot streams)
  std::uint64_t rollouts = 0;    // iSEM's selection by rollouts
  std::uint64_t simulation = 0;  // a simulating learner's own episodes (mcem)
};

// What every learner is given. The references must outlive the run.
struct LearnerRun {
  const LearningData* train = nullptr;
  const LearningData* eval = nullptr;  // iSEM's selection data D_eval (the training data when none)
  std::vector<int> nodes{1};           // |Q_n|: one value for every agent, or one per agent
  int slots = 1;                       // M, for learners with slots
  std::string selection;               // for learners with selections; "" = the learner's default
  LearnerSeeds seeds;
  bool restrict_to_initiation_sets = true;
  const EpisodeSource* simulator = nullptr;  // nullptr: the batch setting (no simulator)
  RolloutReturn rollout_return;              // empty: no simulated scores
  engine::ThreadPool* pool = nullptr;
  // Wraps each PoEM run of a slot learner (IsemConfig::share_run): a sweep shares slot 0 of
  // iteration 1 between its PoEM and iSEM cells. Empty: run directly.
  std::function<PoemResult(int slot, int iteration, const std::function<PoemResult()>& run)> share_run;
};

// One point of a simulating learner's learning curve.
struct CurvePoint {
  std::uint64_t simulated_episodes = 0;
  double value = 0.0;  // its validation estimate of the current controller's value
};

struct LearnerResult {
  JointController controller;
  std::uint64_t simulated_episodes = 0;  // episodes the learner simulated (0 for batch learners)
  // Counters of the sweep's records (PoEM and iSEM; 0 for the others).
  int poem_iterations = 0, poem_runs = 0, isem_restarts = 0, isem_iterations = 0;
  std::vector<double> best_eval_per_iteration;
  std::optional<double> eval_value;  // the learner's own score on D_eval, when it computes one
  std::vector<CurvePoint> curve;     // simulating learners: after each iteration
  nlohmann::json log = nlohmann::json::object();  // the learner's run log (`macdec learn --log`)
};

class Learner {
 public:
  virtual ~Learner() = default;
  virtual std::string name() const = 0;         // e.g. "awr": names algorithms, records, options
  virtual std::string label() const = 0;        // e.g. "advantage-weighted cloning": tables, figures
  virtual bool beyond_paper() const { return false; }  // labelled so in every table
  virtual bool has_nodes() const { return false; }     // learns |Q_n| > 1 controllers (a grid axis)
  virtual bool has_slots() const { return false; }     // has iSEM's M slots (a grid axis)
  virtual bool needs_simulator() const { return false; }
  // What the learner may select its result by ("eq1", "wis", ..., "rollouts"), first the default.
  virtual std::vector<std::string> selections() const { return {}; }
  // The selection `settings` choose when none is named (a sweep's plain "isem").
  virtual std::string default_selection(const LearnerSettings&) const { return selections().empty() ? "" : selections().front(); }
  // The label of the learner selecting by `selection`, for tables and figures.
  virtual std::string label_with(const std::string& selection) const { (void)selection; return label(); }
  // Whether `selection` needs the simulator.
  virtual bool selection_needs_simulator(const std::string& selection) const { return selection == "rollouts"; }
  // The sections it reads, and its fields.
  virtual std::vector<std::string> sections() const = 0;
  virtual std::vector<LearnerField> fields() const = 0;
  // Parses and validates its sections (unknown keys are errors); throws engine::InputError.
  virtual std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const = 0;
  // Runs; throws std::invalid_argument when the inputs do not fit.
  virtual LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const = 0;
};

}  // namespace learning
