#include "models/policies/expert_policy.hpp"

#include <algorithm>

#include "models/observation.hpp"

namespace models {

ExpertPolicy::ExpertPolicy(const Scenario& s) : sites_(s.site_count()) {
  int carriers = 0, others = 0;
  for (int r = 0; r < s.robot_count(); ++r) {
    const RobotType& type = s.robot_type(r);
    RobotPlan plan;
    plan.carrier = type.traits().carry_capacity > 0;
    plan.capacity = type.traits().carry_capacity;
    plan.self_states = type.self_state_count();
    plan.partly_loaded = type.traits().expert_when_partly_loaded;
    const int k = plan.carrier ? carriers++ : others++;
    const int victim_sites = sites_ - 1;
    for (int j = 0; j < victim_sites; ++j) plan.patrol.push_back(1 + (k + j) % victim_sites);
    plan.go_to_site.assign(static_cast<std::size_t>(sites_), -1);
    const auto mas = type.macro_actions();
    plan.macro_actions.assign(mas.begin(), mas.end());
    // The built-in kinds it knows; a type's own macro-actions are never its choice.
    for (std::size_t m = 0; m < mas.size(); ++m) {
      if (mas[m].is("go_to_muster")) plan.go_to_muster = static_cast<int>(m);
      else if (mas[m].is("pick_up")) plan.pick_up = static_cast<int>(m);
      else if (mas[m].is("go_to_site")) plan.go_to_site[static_cast<std::size_t>(mas[m].parameter)] = static_cast<int>(m);
    }
    plans_.push_back(std::move(plan));
  }
  last_patrol_.assign(plans_.size(), -1);
}

void ExpertPolicy::begin_episode(const EpisodeInfo&) { std::fill(last_patrol_.begin(), last_patrol_.end(), -1); }

int ExpertPolicy::next_patrol(const RobotPlan& plan, int last, int location, std::span<const bool> valid) const {
  const int n = static_cast<int>(plan.patrol.size());
  for (int j = 1; j <= n; ++j) {
    const int site = plan.patrol[static_cast<std::size_t>(((last + j) % n + n) % n)];
    const int m = plan.go_to_site[static_cast<std::size_t>(site)];
    if (site != location && m >= 0 && valid[static_cast<std::size_t>(m)]) return m;
  }
  return -1;
}

int ExpertPolicy::recommend(const DecisionContext& c) const {
  const RobotPlan& plan = plans_[static_cast<std::size_t>(c.robot)];
  const Observation o = decode_observation(c.observation, sites_, plan.self_states);
  auto ok = [&](int m) { return m >= 0 && c.valid[static_cast<std::size_t>(m)]; };
  if (plan.carrier) {
    // Partly loaded (holding some, fewer than its capacity): the type's rule.
    const bool at_victims = o.location != 0 && o.location_state >= 1;
    if (o.self_state >= 1 && o.self_state < plan.capacity && plan.partly_loaded == PartialLoadRule::pick_up_here &&
        at_victims && ok(plan.pick_up))
      return plan.pick_up;
    if (o.self_state >= 1 && ok(plan.go_to_muster)) return plan.go_to_muster;
    if (at_victims && ok(plan.pick_up)) return plan.pick_up;
    if (o.second_location_state >= 1 && o.second_location != o.location && o.second_location != 0) {
      const int m = plan.go_to_site[static_cast<std::size_t>(o.second_location)];
      if (ok(m)) return m;
    }
  }
  const int m = next_patrol(plan, last_patrol_[static_cast<std::size_t>(c.robot)], o.location, c.valid);
  if (m >= 0) return m;
  for (std::size_t k = 0; k < c.valid.size(); ++k)
    if (c.valid[k]) return static_cast<int>(k);
  return 0;
}

void ExpertPolicy::commit(int robot, int macro_action) {
  const RobotPlan& plan = plans_[static_cast<std::size_t>(robot)];
  const MacroAction& a = plan.macro_actions[static_cast<std::size_t>(macro_action)];
  if (!a.is("go_to_site")) return;
  const auto it = std::find(plan.patrol.begin(), plan.patrol.end(), a.parameter);
  if (it != plan.patrol.end()) last_patrol_[static_cast<std::size_t>(robot)] = static_cast<int>(it - plan.patrol.begin());
}

PolicyChoice ExpertPolicy::decide(const DecisionContext& c) {
  const int m = recommend(c);
  commit(c.robot, m);
  return {m, 1.0};
}

}  // namespace models
