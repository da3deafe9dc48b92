#pragma once
// Uniform over the valid macro-actions; probability 1 / |valid|. Each robot draws from its own
// policy stream, derived from (seed, episode, robot).
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies").
#include <vector>

#include "models/policy.hpp"

namespace models {

class RandomPolicy final : public Policy {
 public:
  void begin_episode(const EpisodeInfo& info) override;
  PolicyChoice decide(const DecisionContext& context) override;

 private:
  std::vector<engine::RandomStream> streams_;
};

}  // namespace models
