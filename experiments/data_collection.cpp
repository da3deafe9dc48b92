#include "experiments/data_collection.hpp"

#include <memory>
#include <span>

#include <cstdio>
#include <stdexcept>

#include "engine/hash.hpp"
#include "experiments/episode_runner.hpp"
#include "engine/json_input.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/simulator.hpp"

namespace experiments {

std::string scenario_hash(const std::string& scenario_path) {
  return engine::fnv1a_hex(engine::read_json_file(scenario_path).dump());
}

void require_victims(const models::Scenario& scenario) {
  if (scenario.victims.count == 0)
    throw std::runtime_error(scenario.source + ": victims.count: the scenario has no victims, so an episode ends "
                             "before any decision is made; nothing to simulate or record");
  // Only a robot of a type that carries can save a victim: without one every episode reports 0
  // saved, whatever the policy, and nothing can be learned.
  std::string types;
  for (const auto& robot : scenario.robots) {
    const auto& type = *scenario.types[static_cast<std::size_t>(robot.type)];
    if (type.traits().carry_capacity > 0) return;
    if (types.find("\"" + type.name() + "\"") == std::string::npos)
      types += (types.empty() ? "\"" : ", \"") + type.name() + "\" (carry_capacity " +
               std::to_string(type.traits().carry_capacity) + ")";
  }
  throw std::runtime_error(scenario.source + ": robots: no robot can carry a victim (types " + types +
                           "), so no victim can ever be saved; expected at least one robot of a type with "
                           "carry_capacity >= 1");
}

void require_scenario_of_data(const std::string& scenario_path, const std::string& what, const std::string& data_hash,
                              const std::string& data_file) {
  const std::string hash = scenario_hash(scenario_path);
  if (hash != data_hash)
    throw std::runtime_error(what + " " + scenario_path + ": its content hash " + hash + " differs from the scenario_hash " +
                             data_hash + " of the dataset " + data_file +
                             "; on-policy runs must be of the scenario the data was collected on");
}

std::vector<std::string> scenario_warnings(const models::Scenario& scenario) {
  std::vector<std::string> out;
  const auto n = scenario.robots.size();
  bool any_pair = false, any_link = false;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      any_pair = true;
      any_link = any_link || scenario.communication.range(scenario.robots[a].type, scenario.robots[b].type) >= 0.0;
    }
  if (any_pair && !any_link)
    out.push_back(scenario.source + ": communication.ranges: no pair of robots has a range, so the robots never "
                  "communicate (each acts on its own observations only)");
  else if (any_pair && scenario.communication.success_probability == 0.0)
    out.push_back(scenario.source + ": communication.success_probability: 0, so the robots never communicate (each "
                  "acts on its own observations only)");
  return out;
}

learning::Dataset collect_dataset(const CollectionRequest& request, engine::ThreadPool& pool,
                                  const std::function<void(std::size_t)>& progress) {
  const models::Scenario scenario = models::load_scenario(request.scenario_path);
  return collect_dataset(scenario, scenario_hash(request.scenario_path), request, pool, progress);
}

learning::Dataset collect_dataset(const models::Scenario& scenario, const std::string& hash,
                                  const CollectionRequest& request, engine::ThreadPool& pool,
                                  const std::function<void(std::size_t)>& progress) {
  return collect_dataset(scenario, hash, models::builtin_policy_factory(request.policy, scenario, request.rho), request,
                         pool, progress);
}

learning::Dataset collect_dataset(const models::Scenario& scenario, const std::string& hash,
                                  const models::PolicyFactory& factory, const CollectionRequest& request,
                                  engine::ThreadPool& pool, const std::function<void(std::size_t)>& progress) {
  require_victims(scenario);
  learning::Dataset data;
  auto& h = data.header;
  h.scenario_name = scenario.name;
  h.scenario_hash = hash;
  h.behaviour_policy = request.policy;
  h.rho = request.policy == "behaviour" ? request.rho : request.policy == "expert" ? 1.0 : request.policy == "random" ? 0.0 : request.rho;
  h.seed = request.seed;
  h.episode_count = request.episodes;
  h.program_version = MACDEC_VERSION;
  {
    const models::Simulator probe(scenario);
    h.gamma = probe.discount();
    for (int r = 0; r < probe.robot_count(); ++r) {
      learning::AgentSpec agent(probe.type_name(r), probe.observation_count(r), probe.macro_action_count(r));
      // The initiation sets, so that learners and estimators use the policy that is executed.
      const auto M = static_cast<std::size_t>(agent.actions);
      agent.valid.assign(static_cast<std::size_t>(agent.observations) * M, 0);
      std::unique_ptr<bool[]> mask(new bool[M]);
      for (int o = 0; o < agent.observations; ++o) {
        probe.valid_macro_actions(r, o, std::span<bool>(mask.get(), M));
        for (std::size_t m = 0; m < M; ++m) agent.valid[static_cast<std::size_t>(o) * M + m] = mask[m] ? 1 : 0;
      }
      h.agents.push_back(std::move(agent));
    }
  }
  data.episodes.resize(request.episodes);
  run_episodes(
      scenario, factory, request.seed, request.first_episode, request.episodes, pool,
      [&](std::size_t i, models::EpisodeResult& result) { data.episodes[i] = std::move(result.log); }, progress);
  return data;
}

}  // namespace experiments
