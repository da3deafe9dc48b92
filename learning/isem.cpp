#include "learning/isem.hpp"

#include <stdexcept>
#include <string>

namespace learning {

void validate(const IsemConfig& config) {
  if (config.slots < 1) throw std::invalid_argument("iSEM needs at least one slot (M >= 1)");
  if (!(config.epsilon >= 0.0)) throw std::invalid_argument("iSEM epsilon must be >= 0");
  if (config.max_iterations < 1) throw std::invalid_argument("iSEM T_max must be >= 1");
  validate(config.poem);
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
      PoemResult poem = run_poem(train, sample_joint_controller(shapes, stream), config.poem, pool);
      const auto ui = static_cast<std::size_t>(i);
      theta[ui] = std::move(poem.controller);
      poem.controller = {};
      values[ui] = evaluate_off_policy(eval, theta[ui]);
      iteration.runs[r] = IsemSlotRun{i, std::move(poem), values[ui]};
    });
    std::size_t best = 0;
    for (std::size_t i = 1; i < M; ++i)
      if (value_less(values[best], values[i])) best = i;
    resample.clear();
    for (std::size_t i = 0; i < M; ++i)
      if (i != best && !(value_difference(values[best], values[i]) < config.epsilon))  // Theta* is always kept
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
