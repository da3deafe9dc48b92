#pragma once
// Learned Mealy controllers as the simulator's policy: each robot runs its own controller,
// decentralized (it sees only its own observations), drawing from its own policy stream.
#include <memory>
#include <vector>

#include "learning/controller.hpp"
#include "learning/controller_executor.hpp"
#include "models/policy.hpp"

namespace experiments {

class ControllerPolicy final : public models::Policy {
 public:
  explicit ControllerPolicy(std::shared_ptr<const learning::JointController> controller);
  // Throws std::invalid_argument when the controllers do not fit the robots of the episode.
  void begin_episode(const models::EpisodeInfo& info) override;
  models::PolicyChoice decide(const models::DecisionContext& context) override;

 private:
  std::shared_ptr<const learning::JointController> controller_;
  std::vector<learning::ControllerExecutor> executors_;
  std::vector<engine::RandomStream> streams_;
  std::vector<bool> started_;
};

models::PolicyFactory controller_policy_factory(std::shared_ptr<const learning::JointController> controller);

}  // namespace experiments
