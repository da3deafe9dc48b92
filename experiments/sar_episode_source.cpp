#include "experiments/sar_episode_source.hpp"

#include <stdexcept>

#include "experiments/controller_policy.hpp"
#include "experiments/data_collection.hpp"

namespace experiments {

namespace {

CollectionRequest controller_request(double epsilon, std::uint64_t seed, std::size_t count) {
  CollectionRequest r;
  r.policy = "controller";
  r.rho = 1.0 - epsilon;  // the controller's share of the decisions
  r.seed = seed;
  r.episodes = count;
  return r;
}

}  // namespace

SarEpisodeSource::SarEpisodeSource(models::Scenario scenario, std::string scenario_hash)
    : scenario_(std::make_shared<const models::Scenario>(std::move(scenario))), hash_(std::move(scenario_hash)) {
  engine::ThreadPool inline_pool(1);
  // No episodes: only the header (agents, their initiation sets, gamma).
  header_ = collect_dataset(*scenario_, hash_, models::PolicyFactory{}, controller_request(0.0, 0, 0), inline_pool).header;
  header_.behaviour_policy = "controller";
}

learning::Dataset SarEpisodeSource::run(const learning::JointController& controller, double epsilon, std::uint64_t seed,
                                        std::size_t count, engine::ThreadPool& pool) const {
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw std::invalid_argument("SarEpisodeSource: epsilon " + std::to_string(epsilon) + " outside [0, 1]");
  const auto& agents = header_.agents;
  if (controller.agents.size() != agents.size())
    throw std::invalid_argument("the controller has " + std::to_string(controller.agents.size()) +
                                " agents but the scenario has " + std::to_string(agents.size()) + " robots");
  for (std::size_t n = 0; n < agents.size(); ++n)
    if (controller.agents[n].observations() != agents[n].observations || controller.agents[n].actions() != agents[n].actions)
      throw std::invalid_argument("controller of agent " + std::to_string(n) + " has " +
                                  std::to_string(controller.agents[n].observations()) + " observations and " +
                                  std::to_string(controller.agents[n].actions()) + " macro-actions, robot " +
                                  std::to_string(n) + " (" + agents[n].type + ") has " +
                                  std::to_string(agents[n].observations) + " and " + std::to_string(agents[n].actions));
  learning::validate(controller);
  const auto shared = std::make_shared<const learning::JointController>(controller);
  learning::Dataset data =
      collect_dataset(*scenario_, hash_, controller_policy_factory(shared, epsilon), controller_request(epsilon, seed, count), pool);
  data.header.behaviour_controller = controller_fingerprint(controller);
  data.header.behaviour_epsilon = epsilon;
  return data;
}

}  // namespace experiments
