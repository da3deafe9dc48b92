#include "learning/isem.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "learning/valid_sets.hpp"

namespace learning {

const char* epsilon_mode_name(EpsilonMode mode) { return mode == EpsilonMode::absolute ? "absolute" : "relative"; }

EpsilonMode parse_epsilon_mode(const std::string& name) {
  if (name == "absolute") return EpsilonMode::absolute;
  if (name == "relative") return EpsilonMode::relative;
  throw std::invalid_argument("epsilon_mode must be \"absolute\" or \"relative\", not \"" + name + "\"");
}

void validate(const IsemConfig& config) {
  if (config.slots < 1) throw std::invalid_argument("iSEM needs at least one slot (M >= 1)");
  if (!(config.epsilon >= 0.0)) throw std::invalid_argument("iSEM epsilon must be >= 0");
  if (config.max_iterations < 1) throw std::invalid_argument("iSEM T_max must be >= 1");
  validate(config.poem);
}

OffPolicyValue selection_score(double value) {
  OffPolicyValue v;
  v.value = value;
  v.sign = value > 0.0 ? 1 : value < 0.0 ? -1 : 0;
  v.log_abs_value = std::log(std::abs(value));
  return v;
}

OffPolicyValue selection_score(const EstimatorValue& e) {
  OffPolicyValue v;
  if (!e.defined) {
    v.value = -std::numeric_limits<double>::infinity();
    v.sign = -1;
    v.log_abs_value = std::numeric_limits<double>::infinity();
    return v;
  }
  v.value = e.value;
  v.sign = e.sign;
  v.log_abs_value = e.log_abs_value;
  v.effective_sample_size = e.effective_sample_size;
  v.episodes = e.episodes;
  return v;
}

engine::RandomStream isem_slot_stream(std::uint64_t seed, int slot, int iteration) {
  return engine::RandomStream(seed, {static_cast<std::uint64_t>(slot), static_cast<std::uint64_t>(iteration)});
}

IsemResult run_isem(const LearningData& train, const LearningData& eval, std::span<const int> nodes,
                    const IsemConfig& config, engine::ThreadPool& pool) {
  validate(config);
  if (train.agents != eval.agents || train.observations != eval.observations || train.actions != eval.actions)
    throw std::invalid_argument("iSEM: the training and evaluation data have different agents or sizes");
  for (int q : nodes)
    if (q < 1) throw std::invalid_argument("iSEM: controller node counts must be >= 1");
  const std::vector<ControllerShape> shapes = train.shapes(nodes);
  const auto M = static_cast<std::size_t>(config.slots);
  const bool restrict = config.restrict_to_initiation_sets;
  PoemConfig poem_config = config.poem;
  if (restrict && train.has_valid_sets() && poem_config.prior_valid == nullptr) {
    // A MAP prior adds pseudo-counts on valid macro-actions only.
    poem_config.prior_valid = &train.valid;
    poem_config.prior_valid_first = &train.initial_valid;
  }
  const std::vector<ActionRestriction> restrictions = restrict ? action_restrictions(train) : std::vector<ActionRestriction>{};
  const SlotScorer score = config.score ? config.score : SlotScorer([&](const JointController& c, int, int) {
    return evaluate_off_policy(eval, restrict ? executed_controller(c, eval) : c);
  });

  std::vector<JointController> theta(M);
  std::vector<OffPolicyValue> values(M);
  std::vector<int> resample(M);
  for (std::size_t i = 0; i < M; ++i) resample[i] = static_cast<int>(i);  // I = all slots at first
  IsemResult result;
  for (int t = 1; t <= config.max_iterations && !resample.empty(); ++t) {
    IsemIteration iteration;
    iteration.iteration = t;
    iteration.runs.resize(resample.size());
    pool.parallel_for(resample.size(), [&](std::size_t r) {
      const int i = resample[r];
      engine::RandomStream stream = isem_slot_stream(config.seed, i, t);
      JointController start = restrict ? sample_restricted_joint_controller(shapes, restrictions, stream)
                                       : sample_joint_controller(shapes, stream);
      const auto run = [&] { return run_poem(train, std::move(start), poem_config, pool); };
      PoemResult poem = config.share_run ? config.share_run(i, t, run) : run();
      const auto ui = static_cast<std::size_t>(i);
      theta[ui] = std::move(poem.controller);
      poem.controller = {};
      values[ui] = score(theta[ui], i, t);
      iteration.runs[r] = IsemSlotRun{i, std::move(poem), values[ui]};
    });
    std::size_t best = 0;
    for (std::size_t i = 1; i < M; ++i)
      if (value_less(values[best], values[i])) best = i;
    resample.clear();
    const double threshold =
        config.epsilon_mode == EpsilonMode::absolute ? config.epsilon : config.epsilon * std::abs(values[best].value);
    for (std::size_t i = 0; i < M; ++i)
      if (i != best && !(value_difference(values[best], values[i]) < threshold))  // Theta* is always kept
        resample.push_back(static_cast<int>(i));
    iteration.slot_values = values;
    iteration.best_slot = static_cast<int>(best);
    iteration.best_value = values[best];
    result.iterations.push_back(std::move(iteration));
    result.best_slot = static_cast<int>(best);
    result.best_value = values[best];
  }
  result.converged = resample.empty();
  result.best = theta[static_cast<std::size_t>(result.best_slot)];
  return result;
}

}  // namespace learning
