#pragma once
// The behaviour policy that collects data: at each decision the expert's macro-action with
// probability rho, otherwise one drawn uniformly from the valid set, reporting
//   p(m) = rho * [m = expert's choice] + (1 - rho) / |valid|,
// which sums to 1 over the valid set because the expert's choice is always valid (see
// expert_policy.hpp), and is > 0 for every valid m when rho < 1. The expert's patrol memory
// follows the macro-actions actually executed.
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies": the
// behaviour policy).
#include <vector>

#include "models/policies/expert_policy.hpp"

namespace models {

class BehaviourPolicy final : public Policy {
 public:
  BehaviourPolicy(const Scenario& scenario, double rho);
  void begin_episode(const EpisodeInfo& info) override;
  PolicyChoice decide(const DecisionContext& context) override;
  double rho() const { return rho_; }
  // The probability this policy gives `m` at a decision where the expert recommends `expert`.
  double probability(int m, int expert, std::span<const bool> valid) const;
  // The expert's recommendation at the last decision (for tests).
  int last_expert_choice() const { return last_expert_; }

 private:
  ExpertPolicy expert_;
  double rho_;
  std::vector<engine::RandomStream> streams_;
  int last_expert_ = -1;
};

}  // namespace models
