#pragma once
// The paper's learners as registered units (learning/learner.hpp): `poem` (one Dirichlet(1)
// start, docs/learning.md "PoEM") and `isem` (Algorithm 1 with M slots, "iSEM"), which selects
// its slots by eq. 1 on D_eval (the paper), by another estimator, or by simulated rollouts.
// Their fields live in the sections "poem" (both) and "isem" (iSEM only); the defaults are the
// paper's computation (learning/defaults.hpp).
#include <string>

#include "learning/isem.hpp"
#include "learning/learner.hpp"
#include "learning/poem.hpp"

namespace learning {

// Section "poem": the stopping rule and the learning variants (PoemConfig).
struct PoemLearnerSettings : LearnerSettings {
  PoemConfig poem;
  nlohmann::json to_json() const override;
};

// Sections "poem" and "isem".
struct IsemLearnerSettings : PoemLearnerSettings {
  double epsilon = defaults::epsilon;  // value units (absolute) or a fraction of |v*| (relative)
  EpsilonMode epsilon_mode = EpsilonMode::absolute;
  int t_max = defaults::t_max;
  std::string select = "eq1";  // what a plain "isem" selects by
  int rollout_episodes = defaults::rollout_episodes;  // on-policy episodes per slot score (rollouts)
  nlohmann::json to_json() const override;
};

// Reads section "poem" (nullptr: the defaults). Throws engine::InputError.
PoemConfig parse_poem_section(const engine::JsonObject* section);

}  // namespace learning
