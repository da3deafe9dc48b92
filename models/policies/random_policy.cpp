#include "models/policies/random_policy.hpp"

namespace models {

void RandomPolicy::begin_episode(const EpisodeInfo& info) {
  streams_.clear();
  for (std::size_t r = 0; r < info.robots.size(); ++r) streams_.push_back(policy_stream(info, static_cast<int>(r)));
}

PolicyChoice RandomPolicy::decide(const DecisionContext& c) {
  const int n = count_valid(c.valid);
  const int k = streams_[static_cast<std::size_t>(c.robot)].uniform_int(0, n - 1);
  return {nth_valid(c.valid, k), 1.0 / n};
}

}  // namespace models
