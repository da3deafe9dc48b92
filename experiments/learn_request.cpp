#include "experiments/learn_request.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "engine/random_stream.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/dpomdp/dpomdp_episode_source.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/learner_registry.hpp"

namespace experiments {

PreparedLearn prepare_learn(const LearnRequest& request) {
  PreparedLearn p;
  p.learner = learning::find_learner(request.learner);
  if (p.learner == nullptr)
    throw std::invalid_argument("unknown learner \"" + request.learner + "\" (the learners: " + learning::learner_names() + ")");
  const learning::Learner& l = *p.learner;
  p.settings = learning::parse_learner_settings(l, request.fields, engine::JsonSource{request.fields_source});
  const std::vector<std::string> selections = l.selections();
  if (selections.empty()) {
    if (!request.selection.empty() && request.selection != "eq1")
      throw std::invalid_argument("learner " + l.name() + " selects nothing (selection \"" + request.selection + "\")");
  } else {
    p.selection = request.selection.empty() ? l.default_selection(*p.settings) : request.selection;
    if (std::find(selections.begin(), selections.end(), p.selection) == selections.end()) {
      std::string known;
      for (const auto& s : selections) known += (known.empty() ? "" : ", ") + s;
      throw std::invalid_argument("learner " + l.name() + " selects by one of " + known + ", not \"" + p.selection + "\"");
    }
  }
  if (l.has_slots()) {
    p.slots = request.slots.value_or(learning::defaults::isem_slots);
  } else if (request.slots && *request.slots != learning::poem_slots) {
    throw std::invalid_argument("learner " + l.name() + " has no slots: drop M or use M = 1");
  }
  if (!l.has_nodes() && request.nodes != 1)
    throw std::invalid_argument("learner " + l.name() + " learns reactive controllers: |Q| must be 1, not " +
                                std::to_string(request.nodes));
  p.needs_simulator = l.needs_simulator() || (!p.selection.empty() && l.selection_needs_simulator(p.selection));
  return p;
}

learning::LearnerSeeds learn_seeds(std::uint64_t seed) {
  learning::LearnerSeeds s;
  s.learning = seed;
  // Rollouts and simulated episodes draw from streams kept apart from the Dirichlet samples' by a
  // purpose tag.
  const std::uint64_t rollouts_tag[] = {0x726f6c6c6f757473ULL};    // "rollouts"
  const std::uint64_t simulation_tag[] = {0x73696d756c617465ULL};  // "simulate"
  s.rollouts = engine::derive_seed(seed, rollouts_tag);
  s.simulation = engine::derive_seed(seed, simulation_tag);
  return s;
}

learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data, const models::Scenario* scenario,
                                          engine::ThreadPool& pool) {
  if (scenario == nullptr) return run_learn_request(request, prepared, train, train_data, eval_data, nullptr, {}, pool);
  const learning::RolloutReturn rollout = [scenario, &pool](const learning::JointController& c, std::uint64_t seed,
                                                            std::size_t episodes) {
    return evaluate_on_policy(*scenario, controller_policy_factory(std::make_shared<const learning::JointController>(c)),
                              seed, episodes, pool)
        .discounted_return.mean;
  };
  // A learner that simulates runs the scenario; the caller checked that it is the data's.
  const SarEpisodeSource simulator(*scenario, train.header.scenario_hash);
  return run_learn_request(request, prepared, train, train_data, eval_data, &simulator, rollout, pool);
}

learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data, const models::dpomdp::Model& model,
                                          int horizon, engine::ThreadPool& pool) {
  if (train.header.scenario_hash != model.hash)
    throw std::invalid_argument("the training data was collected on problem " + train.header.scenario_hash + " but " +
                                model.name + " is problem " + model.hash);
  const dpomdp::DpomdpEpisodeSource simulator(model, horizon, train.header.gamma);
  return run_learn_request(request, prepared, train, train_data, eval_data, &simulator,
                           learning::rollout_mean_return(simulator, pool), pool);
}

learning::LearnerResult run_learn_request(const LearnRequest& request, const PreparedLearn& prepared,
                                          const learning::Dataset& train, const learning::LearningData& train_data,
                                          const learning::LearningData& eval_data,
                                          const learning::EpisodeSource* simulator,
                                          const learning::RolloutReturn& rollout_return, engine::ThreadPool& pool) {
  const bool missing = prepared.learner->needs_simulator() ? simulator == nullptr : prepared.needs_simulator && !rollout_return;
  if (missing)
    throw std::invalid_argument("learner " + prepared.learner->name() +
                                (prepared.selection.empty() ? "" : " selecting by " + prepared.selection) +
                                " simulates: it needs a scenario or a problem");
  learning::LearnerRun run;
  run.train = &train_data;
  run.eval = &eval_data;
  run.nodes = {request.nodes};
  run.slots = prepared.slots;
  run.selection = prepared.selection;
  run.seeds = learn_seeds(request.seed);
  run.restrict_to_initiation_sets = request.restrict_to_initiation_sets;
  run.pool = &pool;
  run.rollout_return = rollout_return;
  if (prepared.learner->needs_simulator()) run.simulator = simulator;
  learning::LearnerResult result = prepared.learner->learn(*prepared.settings, run);
  result.controller.scenario_hash = train.header.scenario_hash;
  result.controller.agent_types.clear();
  for (const auto& a : train.header.agents) result.controller.agent_types.push_back(a.type);
  return result;
}

}  // namespace experiments
