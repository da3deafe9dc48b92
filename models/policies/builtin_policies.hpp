#pragma once
// Factories of the built-in policies, by name: "random", "expert", "behaviour" (with rho).
// The scenario must outlive the factories and the policies they make.
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies").
#include <string>

#include "models/policy.hpp"
#include "models/scenario.hpp"

namespace models {

PolicyFactory random_policy_factory();
PolicyFactory expert_policy_factory(const Scenario& scenario);
PolicyFactory behaviour_policy_factory(const Scenario& scenario, double rho);
// Throws std::invalid_argument for an unknown name (the message lists the known ones).
PolicyFactory builtin_policy_factory(const std::string& name, const Scenario& scenario, double rho);

}  // namespace models
