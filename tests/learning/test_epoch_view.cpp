#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/epoch_view.hpp"
#include "learning/learning_data.hpp"

using namespace learning;

namespace {

// Three agents, gamma = 0.5. Agent 1 decides twice at t = 2 (a zero-duration macro-action);
// agent 2 decides first at t = 1. Rewards at 0, at decision instants (the tie rule) and between.
engine::EpisodeLog hand_built() {
  engine::EpisodeLog e;
  e.decisions = {
      {0.0, 0, 0, 0, 0.5},   // epoch 0 (tau 0): agent 0 j=0
      {0.0, 1, 1, 1, 0.25},  //                  agent 1 j=0
      {1.0, 0, 2, 1, 0.5},   // epoch 1 (tau 1): agent 0 j=1
      {1.0, 2, 0, 0, 1.0},   //                  agent 2 j=0
      {2.0, 0, 1, 0, 0.5},   // epoch 2 (tau 2): agent 0 j=2
      {2.0, 1, 0, 1, 0.5},   //                  agent 1 j=1
      {2.0, 1, 2, 0, 0.125}, //                  agent 1 j=2 (same instant)
      {4.0, 1, 1, 1, 0.5},   // epoch 3 (tau 4): agent 1 j=3
  };
  e.rewards = {{0.0, 1.0}, {0.5, 2.0}, {1.0, 4.0}, {1.5, 8.0}, {2.0, 16.0}, {3.0, 1.0}, {4.0, 2.0}, {10.0, 3.0}};
  return e;
}

}  // namespace

TEST_CASE("epochs group simultaneous decisions and apply the reward tie rule", "[epochs]") {
  const EpochView v = make_epoch_view(hand_built(), 3, 0.5);
  REQUIRE(v.epochs() == 4);
  CHECK(v.time == std::vector<double>{0.0, 1.0, 2.0, 4.0});
  // j_n(e), computed by hand.
  const std::vector<int> expected_last{0, 0, -1,   // e0
                                       1, 0, 0,    // e1
                                       2, 2, 0,    // e2 (agent 1's last decision at t=2 is its j=2)
                                       2, 3, 0};   // e3
  CHECK(v.last == expected_last);
  CHECK(v.agent_decisions[1] == std::vector<int>{1, 5, 6, 7});
  const double r2 = std::sqrt(2.0);
  // R_0: t=0 (1), t=0.5 (2 * 0.5^0.5), t=1 (tie: belongs to epoch 0, 4 * 0.5^1).
  CHECK(v.reward[0] == Approx(1.0 + r2 + 2.0).epsilon(1e-15));
  // R_1: t=1.5 (8 * 0.5^0.5), t=2 (tie: 16 * 0.5^1).
  CHECK(v.reward[1] == Approx(4.0 * r2 + 8.0).epsilon(1e-15));
  // R_2: t=3 (1 * 0.5), t=4 (tie: 2 * 0.5^2).
  CHECK(v.reward[2] == Approx(1.0).epsilon(1e-15));
  // R_3: t=10 (3 * 0.5^6).
  CHECK(v.reward[3] == Approx(3.0 / 64.0).epsilon(1e-15));
  // The episode value is the discounted return sum_i gamma^t_i r_i.
  CHECK(v.value(0.5) == Approx(7.25 + 3.0 * r2 + 3.0 / 1024.0).epsilon(1e-14));
}

TEST_CASE("prepared data holds behaviour products and shifted rewards per epoch", "[epochs]") {
  const std::vector<AgentSpec> agents{{"a", 3, 2}, {"b", 3, 2}, {"c", 3, 2}};
  const std::vector<engine::EpisodeLog> episodes{hand_built()};
  const LearningData d = prepare(episodes, agents, 0.5);
  REQUIRE(d.total_epochs() == 4);
  CHECK(d.decisions_of(0, 0) == 3);
  CHECK(d.decisions_of(0, 1) == 4);
  CHECK(d.decisions_of(0, 2) == 1);
  CHECK(d.r_min == Approx(3.0 / 64.0));
  // B(j_n(e)) products: e2: agent 0 0.5^3, agent 1 0.25 * 0.5 * 0.125, agent 2 1.0.
  CHECK(std::exp(d.log_behaviour_epoch[2]) == Approx(0.125 * 0.015625).epsilon(1e-14));
  // rt_2 = 0.5^2 (R_2 - r_min) / B.
  CHECK(std::exp(d.log_rt[2]) == Approx(0.25 * (1.0 - 3.0 / 64.0) / (0.125 * 0.015625)).epsilon(1e-13));
  CHECK(d.log_rt[3] == -std::numeric_limits<double>::infinity());  // R_3 = r_min: rt = 0
  // Observations used by delta/lambda (decisions j >= 1) only.
  CHECK(d.seen_observations[0] == std::vector<int>{1, 2});
  CHECK(d.seen_observations[1] == std::vector<int>{0, 1, 2});
  CHECK(d.seen_observations[2].empty());
}

TEST_CASE("episodes that break the epoch rules are rejected", "[epochs]") {
  engine::EpisodeLog e = hand_built();
  e.decisions[0].time = 0.5;
  e.decisions[1].time = 0.5;
  CHECK_THROWS_AS(make_epoch_view(e, 3, 0.5), std::invalid_argument);  // first decision not at 0
  e = hand_built();
  std::swap(e.decisions[2], e.decisions[4]);
  CHECK_THROWS_AS(make_epoch_view(e, 3, 0.5), std::invalid_argument);  // unsorted
  e = hand_built();
  e.decisions[3].agent = 3;
  CHECK_THROWS_AS(make_epoch_view(e, 3, 0.5), std::invalid_argument);
  e = hand_built();
  std::swap(e.rewards[1], e.rewards[2]);
  CHECK_THROWS_AS(make_epoch_view(e, 3, 0.5), std::invalid_argument);
}
