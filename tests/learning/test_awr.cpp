// `awr`, advantage-weighted cloning (docs/learning.md, "awr"): the return-to-go against brute
// force, the weights and the controller against a hand-computed dataset. (The limit beta -> inf
// against the frequency baseline on collected SAR data is in tests/experiments/test_learners_sar.cpp.)
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "learning/awr.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/learning_data.hpp"
#include "tests/learning/synthetic.hpp"

using namespace learning;

namespace {

// One agent, 2 observations, 2 macro-actions, gamma 0.5, three episodes (docs: the tie rule: a
// reward at the instant of a later decision belongs to the decisions before it).
Dataset three_episodes() {
  Dataset d;
  d.header.scenario_name = "hand";
  d.header.scenario_hash = "hand";
  d.header.behaviour_policy = "hand";
  d.header.program_version = "test";
  d.header.gamma = 0.5;
  d.header.agents.push_back({"a", 2, 2});
  auto episode = [](std::vector<engine::Decision> dec, std::vector<engine::Reward> rew) {
    engine::EpisodeLog e;
    e.decisions = std::move(dec);
    e.rewards = std::move(rew);
    return e;
  };
  // time, agent, observation, action, probability
  d.episodes.push_back(episode({{0, 0, 0, 0, 0.5}, {1, 0, 1, 1, 0.5}}, {{0, 1}, {1, 2}, {2, 4}}));
  d.episodes.push_back(episode({{0, 0, 0, 1, 0.5}, {2, 0, 1, 0, 0.5}}, {{2, 8}}));
  d.episodes.push_back(episode({{0, 0, 0, 0, 0.5}, {1, 0, 0, 1, 0.5}}, {{1, 4}, {3, 8}}));
  d.header.episode_count = 3;
  return d;
}

}  // namespace

TEST_CASE("awr's weights on a hand-computed 3-episode dataset", "[awr]") {
  const LearningData data = prepare(three_episodes());
  // G, by hand: episode 0: 1 + 0.5 * 2 + 0.25 * 4 = 3 at t = 0; 0.5 * 4 = 2 at t = 1 (the reward
  // at t = 1 belongs to the decision before). Episode 1: 0.25 * 8 = 2; 0 (nothing after t = 2).
  // Episode 2: 0.5 * 4 + 0.125 * 8 = 3; 0.25 * 8 = 2.
  const std::vector<double> G{3, 2, 2, 0, 3, 2};
  // V(o0) = (3 + 2 + 3 + 2) / 4 = 2.5 (ep 0 d 0, ep 1 d 0, ep 2 d 0 and d 1), V(o1) = (2 + 0) / 2 = 1.
  const std::vector<double> A{0.5, 1, -0.5, -1, 0.5, -0.5};
  const double s = std::sqrt(0.5);  // sqrt((4 * 0.25 + 2 * 1) / 6)
  AwrSettings settings;
  settings.beta = 1.0;
  settings.w_max = 3.0;
  const AwrWeights w = awr_weights(data, settings);
  REQUIRE(w.return_to_go.size() == 6u);
  CHECK(w.scale == Approx(s).epsilon(1e-15));
  for (std::size_t i = 0; i < 6; ++i) {
    CAPTURE(i);
    CHECK(w.return_to_go[i] == Approx(G[i]).epsilon(1e-15));
    CHECK(w.advantage[i] == Approx(A[i]).epsilon(1e-15).margin(1e-15));
    CHECK(w.weight[i] == Approx(std::min(std::exp(A[i] / s), 3.0)).epsilon(1e-14));
  }
  CHECK(w.weight[1] == 3.0);  // exp(sqrt 2) = 4.11 is capped
  // Totals: o0: m0 2 exp(0.5 / s) = 4.06 against m1 2 exp(-0.5 / s) = 0.99; o1: m1 3 against m0
  // exp(-1 / s) = 0.24. The frequency baseline ties o1 (1 : 1) and takes m0; awr takes m1.
  const JointController greedy = awr_controller(data, settings);
  CHECK(greedy.agents[0].lambda(0, 0) == 1.0);
  CHECK(greedy.agents[0].lambda(1, 1) == 1.0);
  CHECK(greedy.agents[0].lambda0(0, 0) == 1.0);
  CHECK(frequency_controller(data).agents[0].lambda(1, 0) == 1.0);
  settings.greedy = false;
  const JointController soft = awr_controller(data, settings);
  const double low = std::exp(-1.0 / s);
  CHECK(soft.agents[0].lambda(1, 0) == Approx(low / (low + 3.0)).epsilon(1e-14));
  CHECK(soft.agents[0].lambda(1, 1) == Approx(3.0 / (low + 3.0)).epsilon(1e-14));
  const double up = std::exp(0.5 / s), down = std::exp(-0.5 / s);
  CHECK(soft.agents[0].lambda0(0, 0) == Approx(2 * up / (2 * up + down)).epsilon(1e-14));
  // beta = +inf: every weight 1, the counts.
  settings.beta = std::numeric_limits<double>::infinity();
  for (double x : awr_weights(data, settings).weight) CHECK(x == 1.0);
  // Bad settings name the field.
  settings.beta = 0.0;
  CHECK_THROWS_WITH(awr_weights(data, settings), Catch::Contains("beta"));
  settings.beta = 1.0;
  settings.w_max = -1.0;
  CHECK_THROWS_WITH(awr_weights(data, settings), Catch::Contains("w_max"));
}

TEST_CASE("awr's return-to-go equals a brute-force sum over each episode's rewards", "[awr]") {
  for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
    testing::SyntheticSpec spec;
    spec.agents = 1 + static_cast<int>(seed % 3);
    spec.decisions = 2 + static_cast<int>(seed % 4);
    spec.max_duration = 1 + static_cast<int>(seed % 3);
    spec.gamma = seed % 2 ? 0.9 : 1.0;
    spec.seed = seed;
    const Dataset d = testing::synthetic_dataset(spec, 12);
    const LearningData data = prepare(d);
    const AwrWeights w = awr_weights(data, {});
    // Brute force: decision at t takes every reward at t_r > t (t = 0: t_r >= 0), times gamma^(t_r - t).
    std::size_t i = 0;
    double squares = 0.0;
    std::vector<double> all;
    for (const auto& e : d.episodes)
      for (int n = 0; n < spec.agents; ++n)
        for (const auto& dec : e.decisions) {
          if (dec.agent != n) continue;
          double g = 0.0;
          for (const auto& r : e.rewards)
            if (r.time > dec.time || dec.time == 0.0) g += std::pow(spec.gamma, r.time - dec.time) * r.value;
          CAPTURE(seed, i, dec.time);
          REQUIRE(i < w.return_to_go.size());
          CHECK(w.return_to_go[i] == Approx(g).epsilon(1e-12).margin(1e-12));
          squares += w.advantage[i] * w.advantage[i];
          ++i;
        }
    CHECK(i == w.return_to_go.size());
    CHECK(w.scale == Approx(std::sqrt(squares / static_cast<double>(i))).epsilon(1e-12));
  }
}
