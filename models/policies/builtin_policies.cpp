#include "models/policies/builtin_policies.hpp"

#include <stdexcept>

#include "models/policies/behaviour_policy.hpp"
#include "models/policies/expert_policy.hpp"
#include "models/policies/random_policy.hpp"

namespace models {

PolicyFactory random_policy_factory() {
  return [] { return std::unique_ptr<Policy>(std::make_unique<RandomPolicy>()); };
}

PolicyFactory expert_policy_factory(const Scenario& scenario) {
  const Scenario* s = &scenario;
  return [s] { return std::unique_ptr<Policy>(std::make_unique<ExpertPolicy>(*s)); };
}

PolicyFactory behaviour_policy_factory(const Scenario& scenario, double rho) {
  if (!(rho >= 0.0 && rho <= 1.0)) throw std::invalid_argument("behaviour policy: rho must be in [0, 1]");
  const Scenario* s = &scenario;
  return [s, rho] { return std::unique_ptr<Policy>(std::make_unique<BehaviourPolicy>(*s, rho)); };
}

PolicyFactory builtin_policy_factory(const std::string& name, const Scenario& scenario, double rho) {
  if (name == "random") return random_policy_factory();
  if (name == "expert") return expert_policy_factory(scenario);
  if (name == "behaviour") return behaviour_policy_factory(scenario, rho);
  throw std::invalid_argument("unknown policy '" + name + "' (known: random, expert, behaviour)");
}

}  // namespace models
