#include "learning/poem.hpp"

#include <cmath>
#include <stdexcept>

#include "learning/e_step.hpp"

namespace learning {

void validate(const PoemConfig& config) {
  if (!(config.tolerance >= 0.0)) throw std::invalid_argument("PoEM tolerance must be >= 0");
  if (config.max_iterations < 0) throw std::invalid_argument("PoEM max_iterations must be >= 0");
  if (config.e_step_chunks < 1) throw std::invalid_argument("PoEM e_step_chunks must be >= 1");
  if (config.e_step_min_chunk_episodes < 1) throw std::invalid_argument("PoEM e_step_min_chunk_episodes must be >= 1");
}

PoemResult run_poem(const LearningData& train, JointController initial, const PoemConfig& config,
                    engine::ThreadPool& pool) {
  validate(config);
  check_compatible(train, initial);
  validate(initial);
  std::vector<ControllerShape> shapes;
  for (const auto& c : initial.agents) shapes.push_back(c.shape);
  EStep e_step(train, shapes, config.e_step_chunks, config.e_step_min_chunk_episodes);
  PoemResult result;
  result.controller = std::move(initial);
  for (int it = 0;; ++it) {
    const ExpectedCounts& counts = e_step.run(result.controller, pool);
    result.log_objective.push_back(counts.log_objective);
    if (counts.log_objective == ExpectedCounts::kNoTerms) {  // every rt is 0: nothing to learn
      result.converged = true;
      break;
    }
    if (it > 0) {
      const double gain = std::expm1(result.log_objective[static_cast<std::size_t>(it)] -
                                     result.log_objective[static_cast<std::size_t>(it) - 1]);
      if (gain < config.tolerance) {
        result.converged = true;
        break;
      }
    }
    if (it == config.max_iterations) break;
    m_step(counts, train, result.controller);
    result.iterations = it + 1;
  }
  return result;
}

PoemResult run_poem(const LearningData& train, JointController initial, const PoemConfig& config) {
  engine::ThreadPool inline_pool(1);
  return run_poem(train, std::move(initial), config, inline_pool);
}

}  // namespace learning
