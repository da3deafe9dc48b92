#pragma once
// One learning run outside a sweep: a registered learner (learning/learner_registry.hpp) on a
// training and an evaluation dataset, with the SAR simulator as its environment when a scenario
// is given (for iSEM's selection by rollouts and for learners that simulate). `macdec learn`
// and the Python bindings call this; a sweep builds its runs itself (sweep/cell_runner.cpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/thread_pool.hpp"
#include "learning/dataset.hpp"
#include "learning/defaults.hpp"
#include "learning/episode_source.hpp"
#include "learning/learner.hpp"
#include "learning/learning_data.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/scenario.hpp"

namespace experiments {

struct LearnRequest {
  std::string learner = "isem";  // a registered learner's name
  std::string selection;         // learners with selections: "" = the one its fields choose
  // The learner's fields by section, e.g. {"awr": {"beta": 2}}; parsed once, before any work.
  nlohmann::json fields = nlohmann::json::object();
  std::string fields_source = "fields";  // names the fields in error messages
  int nodes = 1;                          // |Q_n| for every agent
  std::optional<int> slots;               // M (default: learning::defaults::isem_slots)
  std::uint64_t seed = learning::defaults::seed;
  bool restrict_to_initiation_sets = true;
};

// The validated request: throws engine::InputError for fields, std::invalid_argument for the rest
// (an unknown learner or selection, slots for a learner without slots, a selection that needs
// the simulator without a scenario).
struct PreparedLearn {
  const learning::Learner* learner = nullptr;
  std::shared_ptr<const learning::LearnerSettings> settings;
  std::string selection;  // resolved ("" for learners without selections)
  int slots = 1;
  bool needs_simulator = false;
};
PreparedLearn prepare_learn(const LearnRequest& request);

// The seeds of a run outside a sweep, derived from the master seed with a tag per purpose.
learning::LearnerSeeds learn_seeds(std::uint64_t seed);

// Runs it. `scenario` may be nullptr unless the learner or its selection simulates. The result's
// controller is stamped with the training data's scenario hash and agent types.
learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data, const models::Scenario* scenario,
                                          engine::ThreadPool& pool);

// The same with a .dpomdp problem's simulator: episodes of `horizon` steps at the training
// data's discount. Throws std::invalid_argument when the data was not collected on `model`.
learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data, const models::dpomdp::Model& model,
                                          int horizon, engine::ThreadPool& pool);

// The same in any environment (e.g. a .dpomdp problem's, experiments/dpomdp/dpomdp_episode_source.hpp):
// `simulator` for learners that simulate, `rollout_return` for iSEM's selection by rollouts;
// nullptr and empty in the batch setting. Throws std::invalid_argument when one is needed and missing.
learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data,
                                          const learning::EpisodeSource* simulator,
                                          const learning::RolloutReturn& rollout_return, engine::ThreadPool& pool);

}  // namespace experiments
