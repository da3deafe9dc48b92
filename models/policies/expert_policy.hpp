#pragma once
// The hand-coded expert of the spec (deterministic, probability 1):
//  carrier (UGV): holding -> GoToMuster (a carrier holding fewer than its capacity follows its
//    type's PartialLoadRule first: by default PickUp again at a victim site whose state >= 1);
//    at a victim site whose state >= 1 -> PickUp;
//    second location state >= 1 at another victim site -> GoToSite(second location);
//    else the next site of its own patrol order (the k-th carrier starts at victim site k+1
//    and cycles through the victim sites).
//  non-carrier (UAV): the next site of its patrol order (the k-th non-carrier starts at
//    victim site k+1, so the single UAV cycles 1, 2, ..., s-1).
// Patrol memory is per robot: after any executed GoToSite(i), the patrol continues after i.
// A patrol step skips the current location. If a rule's macro-action is outside the
// initiation set the next rule applies; if none applies (never with the default initiation
// sets), the lowest-index valid macro-action is taken. So the expert's choice is always valid.
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies": the expert
// UGV and UAV).
#include <vector>

#include "models/policy.hpp"
#include "models/scenario.hpp"

namespace models {

class ExpertPolicy final : public Policy {
 public:
  explicit ExpertPolicy(const Scenario& scenario);
  void begin_episode(const EpisodeInfo& info) override;
  PolicyChoice decide(const DecisionContext& context) override;

  // The expert's macro-action for this decision, without updating its memory.
  int recommend(const DecisionContext& context) const;
  // Updates the robot's patrol memory with the macro-action actually executed.
  void commit(int robot, int macro_action);

 private:
  struct RobotPlan {
    bool carrier = false;
    int capacity = 0, self_states = 2;
    PartialLoadRule partly_loaded = PartialLoadRule::pick_up_here;
    std::vector<int> patrol;  // victim sites in patrol order
    int go_to_muster = -1, pick_up = -1;
    std::vector<int> go_to_site;  // by site: macro-action index, -1 when not offered
    std::vector<MacroAction> macro_actions;
  };
  int next_patrol(const RobotPlan& plan, int last, int location, std::span<const bool> valid) const;

  int sites_;
  std::vector<RobotPlan> plans_;
  std::vector<int> last_patrol_;  // per robot: index in its patrol order, -1 before any
};

}  // namespace models
