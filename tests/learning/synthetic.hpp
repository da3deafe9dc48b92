#pragma once
// Synthetic, domain-free datasets for the learning tests and benchmark: asynchronous agents with
// integer-valued macro-action durations (so decisions and rewards often coincide in time), a
// behaviour policy mixing a fixed "expert" map (share rho) with uniform choices, and rewards for
// expert-like choices, some at the same instant as the next decision.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/decision_log.hpp"
#include "engine/random_stream.hpp"
#include "learning/dataset.hpp"

namespace learning::testing {

struct SyntheticSpec {
  int agents = 2;
  int observations = 3;
  int actions = 3;
  int decisions = 4;  // per agent and episode
  int max_duration = 2;
  double rho = 0.5;
  double gamma = 0.9;
  std::uint64_t seed = 1;
};

// Puts an episode built agent by agent into time order (decisions and rewards; ties keep the
// order they were added in).
inline void sort_by_time(engine::EpisodeLog& e) {
  std::stable_sort(e.decisions.begin(), e.decisions.end(),
                   [](const engine::Decision& a, const engine::Decision& b) { return a.time < b.time; });
  std::stable_sort(e.rewards.begin(), e.rewards.end(),
                   [](const engine::Reward& a, const engine::Reward& b) { return a.time < b.time; });
}

inline int expert_action(const SyntheticSpec& s, int agent, int observation) {
  return (observation * 7 + agent * 3) % s.actions;
}

inline Dataset synthetic_dataset(const SyntheticSpec& s, std::size_t episodes) {
  Dataset d;
  d.header.scenario_name = "synthetic";
  d.header.scenario_hash = "synthetic-v1";
  d.header.behaviour_policy = "expert-uniform mixture";
  d.header.rho = s.rho;
  d.header.seed = s.seed;
  d.header.program_version = "test";
  d.header.gamma = s.gamma;
  for (int n = 0; n < s.agents; ++n) d.header.agents.push_back({"agent" + std::to_string(n), s.observations, s.actions});
  for (std::size_t k = 0; k < episodes; ++k) {
    engine::RandomStream rng(s.seed, {k});
    engine::EpisodeLog e;
    for (int n = 0; n < s.agents; ++n) {
      double t = 0.0;
      for (int j = 0; j < s.decisions; ++j) {
        engine::Decision dec;
        dec.time = t;
        dec.agent = n;
        dec.observation = rng.uniform_int(0, s.observations - 1);
        const int expert = expert_action(s, n, dec.observation);
        dec.action = rng.bernoulli(s.rho) ? expert : rng.uniform_int(0, s.actions - 1);
        dec.probability = (dec.action == expert ? s.rho : 0.0) + (1.0 - s.rho) / s.actions;
        e.decisions.push_back(dec);
        const double duration = rng.uniform_int(1, s.max_duration);
        t += duration;
        // A reward when the macro-action completes (the same instant as the next decision).
        if (dec.action == expert) e.rewards.push_back({t, 1.0 + 0.5 * n});
        if (rng.bernoulli(0.3)) e.rewards.push_back({t - 0.5 * duration, rng.uniform(-1.0, 0.5)});
      }
    }
    sort_by_time(e);
    d.episodes.push_back(std::move(e));
  }
  d.header.episode_count = d.episodes.size();
  return d;
}

}  // namespace learning::testing
