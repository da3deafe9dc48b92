#include "experiments/dpomdp/dpomdp_episode_source.hpp"

#include <memory>
#include <stdexcept>

namespace experiments::dpomdp {

DpomdpEpisodeSource::DpomdpEpisodeSource(const Model& model, int horizon, double discount)
    : model_(&model), horizon_(horizon), discount_(discount) {
  if (horizon < 1) throw std::invalid_argument("DpomdpEpisodeSource: the horizon must be at least 1");
  if (!(discount > 0.0 && discount <= 1.0)) throw std::invalid_argument("DpomdpEpisodeSource: the discount must be in (0, 1]");
}

learning::DatasetHeader DpomdpEpisodeSource::header() const {
  learning::DatasetHeader h;
  h.scenario_name = model_->name;
  h.scenario_hash = model_->hash;
  h.behaviour_policy = "controller";
  h.rho = 1.0;
  h.program_version = MACDEC_VERSION;
  h.gamma = discount_;
  h.agents = agent_specs(*model_);
  return h;
}

learning::Dataset DpomdpEpisodeSource::run(const learning::JointController& controller, double epsilon,
                                           std::uint64_t seed, std::size_t count, engine::ThreadPool& pool) const {
  CollectOptions o;
  o.horizon = horizon_;
  o.discount = discount_;
  o.policy = "controller";
  o.controller = std::make_shared<const learning::JointController>(controller);
  o.epsilon = epsilon;
  o.episodes = count;
  o.seed = seed;
  return collect_dataset(*model_, o, pool);
}

}  // namespace experiments::dpomdp
