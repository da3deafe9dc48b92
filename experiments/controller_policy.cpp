#include "experiments/controller_policy.hpp"

#include <stdexcept>
#include <string>

namespace experiments {

ControllerPolicy::ControllerPolicy(std::shared_ptr<const learning::JointController> controller, double epsilon)
    : controller_(std::move(controller)), epsilon_(epsilon) {
  if (!controller_) throw std::invalid_argument("ControllerPolicy: no controller");
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw std::invalid_argument("ControllerPolicy: epsilon " + std::to_string(epsilon) + " outside [0, 1]");
}

void ControllerPolicy::begin_episode(const models::EpisodeInfo& info) {
  const auto& agents = controller_->agents;
  if (agents.size() != info.robots.size())
    throw std::invalid_argument("controller has " + std::to_string(agents.size()) + " agents but the scenario has " +
                                std::to_string(info.robots.size()) + " robots");
  const auto& types = controller_->agent_types;
  for (std::size_t n = 0; n < agents.size() && types.size() == agents.size(); ++n) {
    const std::string robot_type(info.robots[n].type_name);
    if (!types[n].empty() && !robot_type.empty() && types[n] != robot_type)
      throw std::invalid_argument("controller of agent " + std::to_string(n) + " was learned for robot type \"" +
                                  types[n] + "\" but robot " + std::to_string(n) + " of the scenario is a \"" +
                                  robot_type + "\"");
  }
  for (std::size_t n = 0; n < agents.size(); ++n) {
    const auto& r = info.robots[n];
    if (agents[n].observations() != r.observation_count || agents[n].actions() != r.macro_action_count)
      throw std::invalid_argument("controller of agent " + std::to_string(n) + " has " +
                                  std::to_string(agents[n].observations()) + " observations and " +
                                  std::to_string(agents[n].actions()) + " macro-actions, robot " + std::to_string(n) +
                                  " (" + std::string(r.type_name) + ") has " + std::to_string(r.observation_count) +
                                  " and " + std::to_string(r.macro_action_count));
  }
  executors_.clear();
  streams_.clear();
  explore_streams_.clear();
  // Streams first: executors keep a pointer to theirs, so the vector must not reallocate later.
  streams_.reserve(agents.size());
  for (std::size_t n = 0; n < agents.size(); ++n) streams_.push_back(models::policy_stream(info, static_cast<int>(n)));
  if (epsilon_ > 0.0) {
    explore_streams_.reserve(agents.size());
    for (std::size_t n = 0; n < agents.size(); ++n)
      explore_streams_.push_back(models::policy_stream(info, static_cast<int>(n), 1));
  }
  executors_.reserve(agents.size());
  for (std::size_t n = 0; n < agents.size(); ++n) {
    executors_.emplace_back(agents[n], epsilon_);
    executors_.back().reset(streams_[n], epsilon_ > 0.0 ? &explore_streams_[n] : nullptr);
  }
  started_.assign(agents.size(), false);
}

models::PolicyChoice ControllerPolicy::decide(const models::DecisionContext& context) {
  const auto n = static_cast<std::size_t>(context.robot);
  const bool first = !started_[n];
  started_[n] = true;
  const auto choice = executors_[n].act(context.observation, context.valid, first);
  return {choice.action, choice.probability};
}

models::PolicyFactory controller_policy_factory(std::shared_ptr<const learning::JointController> controller,
                                                double epsilon) {
  return [controller, epsilon] { return std::make_unique<ControllerPolicy>(controller, epsilon); };
}

}  // namespace experiments
