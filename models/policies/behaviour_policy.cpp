#include "models/policies/behaviour_policy.hpp"

#include <stdexcept>

namespace models {

BehaviourPolicy::BehaviourPolicy(const Scenario& scenario, double rho) : expert_(scenario), rho_(rho) {
  if (!(rho >= 0.0 && rho <= 1.0)) throw std::invalid_argument("BehaviourPolicy: rho must be in [0, 1]");
}

void BehaviourPolicy::begin_episode(const EpisodeInfo& info) {
  expert_.begin_episode(info);
  streams_.clear();
  for (std::size_t r = 0; r < info.robots.size(); ++r) streams_.push_back(policy_stream(info, static_cast<int>(r)));
}

double BehaviourPolicy::probability(int m, int expert, std::span<const bool> valid) const {
  if (m < 0 || static_cast<std::size_t>(m) >= valid.size() || !valid[static_cast<std::size_t>(m)]) return 0.0;
  return (m == expert ? rho_ : 0.0) + (1.0 - rho_) / count_valid(valid);
}

PolicyChoice BehaviourPolicy::decide(const DecisionContext& c) {
  engine::RandomStream& stream = streams_[static_cast<std::size_t>(c.robot)];
  const int expert = expert_.recommend(c);
  last_expert_ = expert;
  int m = expert;
  if (!(stream.uniform01() < rho_)) m = nth_valid(c.valid, stream.uniform_int(0, count_valid(c.valid) - 1));
  expert_.commit(c.robot, m);
  return {m, probability(m, expert, c.valid)};
}

}  // namespace models
