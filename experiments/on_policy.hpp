#pragma once
// On-policy evaluation: a policy (learned controllers, the expert, the behaviour policy) run
// in the simulator for N episodes; mean and standard error of the discounted return and of
// the victims saved and lost per episode.
#include <cstdint>

#include "engine/thread_pool.hpp"
#include "experiments/statistics.hpp"
#include "models/policy.hpp"
#include "models/scenario.hpp"

namespace experiments {

struct OnPolicyResult {
  Statistic discounted_return;
  Statistic saved;
  Statistic lost;
};

OnPolicyResult evaluate_on_policy(const models::Scenario& scenario, const models::PolicyFactory& factory,
                                  std::uint64_t seed, std::size_t episodes, engine::ThreadPool& pool);

}  // namespace experiments
