#pragma once
// Learned Mealy controllers as the simulator's policy: each robot runs its own controller,
// decentralized (it sees only its own observations), drawing from its own policy stream.
// With epsilon E > 0 each decision is, with probability E, a uniformly random valid
// macro-action instead (learning::ControllerExecutor), drawn from a second stream of the robot
// (policy_stream tag 1), so the controller's own draws are those of E = 0; the probability
// returned is the mixture's with the nodes summed out.
#include <memory>
#include <vector>

#include "learning/controller.hpp"
#include "learning/controller_executor.hpp"
#include "models/policy.hpp"

namespace experiments {

class ControllerPolicy final : public models::Policy {
 public:
  // epsilon in [0, 1]; std::invalid_argument otherwise.
  explicit ControllerPolicy(std::shared_ptr<const learning::JointController> controller, double epsilon = 0.0);
  // Throws std::invalid_argument when the controllers do not fit the robots of the episode.
  void begin_episode(const models::EpisodeInfo& info) override;
  models::PolicyChoice decide(const models::DecisionContext& context) override;

 private:
  std::shared_ptr<const learning::JointController> controller_;
  std::vector<learning::ControllerExecutor> executors_;
  double epsilon_ = 0.0;
  std::vector<engine::RandomStream> streams_;
  std::vector<engine::RandomStream> explore_streams_;
  std::vector<bool> started_;
};

models::PolicyFactory controller_policy_factory(std::shared_ptr<const learning::JointController> controller,
                                                double epsilon = 0.0);

}  // namespace experiments
