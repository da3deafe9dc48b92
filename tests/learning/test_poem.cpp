#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/e_step.hpp"
#include "learning/off_policy.hpp"
#include "learning/poem.hpp"
#include "tests/learning/synthetic.hpp"

using namespace learning;
using learning::testing::SyntheticSpec;
using learning::testing::synthetic_dataset;

namespace {

bool all_finite(const JointController& jc) {
  for (const auto& c : jc.agents)
    if (!c.mu.allFinite() || !c.lambda0.allFinite() || !c.delta.allFinite() || !c.lambda.allFinite()) return false;
  return true;
}

// Two agents, one game decision each (their second decision, at t = 1; the first, at t = 0, is
// a dummy start with observation 0). Agent n privately sees a bit b_n (observation 1 + b_n) and
// picks m_n in {0, 1}. Reward at t = 2: [m_0 == b_0] + [m_1 == b_1] + 0.8 [m_0 == m_1].
// Deterministic reactive policies: "follow your bit" gives 1 + 1 + 0.4 = 2.4 and is the unique
// optimum (constant policies give at most 1.9, and no other policy is a local optimum). The
// behaviour data enumerate every (start action, bit, game action) combination once, uniformly.
Dataset coordination_game() {
  Dataset d;
  d.header.gamma = 0.9;
  d.header.agents = {{"a", 3, 2}, {"b", 3, 2}};
  for (int s0 = 0; s0 < 2; ++s0)
    for (int s1 = 0; s1 < 2; ++s1)
      for (int b0 = 0; b0 < 2; ++b0)
        for (int b1 = 0; b1 < 2; ++b1)
          for (int m0 = 0; m0 < 2; ++m0)
            for (int m1 = 0; m1 < 2; ++m1) {
              engine::EpisodeLog e;
              e.decisions = {{0.0, 0, 0, s0, 0.5}, {0.0, 1, 0, s1, 0.5}, {1.0, 0, 1 + b0, m0, 0.5},
                             {1.0, 1, 1 + b1, m1, 0.5}};
              e.rewards = {{2.0, (m0 == b0 ? 1.0 : 0.0) + (m1 == b1 ? 1.0 : 0.0) + (m0 == m1 ? 0.8 : 0.0)}};
              d.episodes.push_back(e);
            }
  d.header.episode_count = d.episodes.size();
  return d;
}

}  // namespace

TEST_CASE("the PoEM objective never decreases", "[poem]") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const SyntheticSpec spec{static_cast<int>(2 + seed % 2), 4, 3, 6, 3, 0.4, 0.9, seed};
    const LearningData d = prepare(synthetic_dataset(spec, 40));
    for (int Q : {1, 2, 3}) {
      engine::RandomStream s(seed, {static_cast<std::uint64_t>(Q)});
      PoemConfig config;
      config.tolerance = 0.0;
      config.max_iterations = 40;
      const PoemResult r = run_poem(d, sample_joint_controller(d.shapes(std::vector<int>{Q}), s), config);
      // Tolerance 0: runs 40 updates unless the gain reaches rounding level (then "converged").
      REQUIRE(r.log_objective.size() == static_cast<std::size_t>(r.iterations) + 1);
      CHECK((r.iterations == 40 || r.converged));
      CHECK(r.iterations >= 8);
      for (std::size_t i = 1; i < r.log_objective.size(); ++i) {
        INFO("seed " << seed << " Q " << Q << " iteration " << i);
        CHECK(r.log_objective[i] >= r.log_objective[i - 1] - 1e-12 * std::abs(r.log_objective[i - 1]));
      }
      CHECK(r.log_objective.back() > r.log_objective.front());
      CHECK(all_finite(r.controller));
      CHECK_NOTHROW(validate(r.controller));
    }
  }
}

TEST_CASE("PoEM stops on the relative tolerance", "[poem]") {
  const LearningData d = prepare(synthetic_dataset({2, 3, 3, 5, 2, 0.5, 0.9, 9}, 30));
  engine::RandomStream s(4, {});
  PoemConfig config;
  config.tolerance = 1e-3;
  const PoemResult r = run_poem(d, sample_joint_controller(d.shapes(std::vector<int>{2}), s), config);
  CHECK(r.converged);
  CHECK(r.iterations < 300);
  REQUIRE(r.log_objective.size() == static_cast<std::size_t>(r.iterations) + 1);
  const double last_gain = std::expm1(r.log_objective[r.log_objective.size() - 1] - r.log_objective[r.log_objective.size() - 2]);
  CHECK(last_gain < 1e-3);
}

TEST_CASE("rows without counts keep their values", "[poem]") {
  const SyntheticSpec spec{2, 5, 3, 4, 2, 0.5, 0.9, 3};
  Dataset data = synthetic_dataset(spec, 20);
  for (auto& e : data.episodes)
    for (auto& dec : e.decisions) dec.observation = std::min(dec.observation, 3);  // observation 4 never seen
  const LearningData d = prepare(data);
  engine::RandomStream s(8, {});
  const JointController start = sample_joint_controller(d.shapes(std::vector<int>{2}), s);
  PoemConfig config;
  config.max_iterations = 5;
  config.tolerance = 0.0;
  const PoemResult r = run_poem(d, start, config);
  for (std::size_t n = 0; n < start.agents.size(); ++n) {
    for (int q = 0; q < 2; ++q) {
      CHECK(r.controller.agents[n].delta.row(4 * 2 + q) == start.agents[n].delta.row(4 * 2 + q));
      CHECK(r.controller.agents[n].lambda.row(4 * 2 + q) == start.agents[n].lambda.row(4 * 2 + q));
    }
    CHECK(r.controller.agents[n].lambda.row(1 * 2) != start.agents[n].lambda.row(1 * 2));
  }
}

TEST_CASE("PoEM with |Q| = 1 finds the known optimum of a coordination game from random starts", "[poem]") {
  const Dataset data = coordination_game();
  const LearningData d = prepare(data);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    engine::RandomStream s(seed, {77});
    const PoemResult r = run_poem(d, sample_joint_controller(d.shapes(std::vector<int>{1}), s));
    for (int n = 0; n < 2; ++n) {
      INFO("seed " << seed << " agent " << n);
      const Controller& c = r.controller.agents[static_cast<std::size_t>(n)];
      CHECK(c.lambda_at(0, 1, 0) > 0.99);  // bit 0 -> macro-action 0
      CHECK(c.lambda_at(0, 2, 1) > 0.99);  // bit 1 -> macro-action 1
    }
    // V = 0.9^2 * 2.4 for the optimal policy (reward at t = 2).
    CHECK(evaluate_off_policy(d, r.controller).value == Approx(0.81 * 2.4).epsilon(0.01));
  }
}

TEST_CASE("no NaN or infinity with rho = 0.5, long episodes and small behaviour probabilities", "[poem][numerics]") {
  // 3 agents x 300 decisions, 8 macro-actions: behaviour probabilities 1/16 or 9/16, so
  // prod 1/B reaches ~e^2400 and prod L ~e^-1800: far outside the double range.
  const SyntheticSpec spec{3, 6, 8, 300, 3, 0.5, 0.99, 13};
  const LearningData d = prepare(synthetic_dataset(spec, 12));
  double min_log_b = 0.0;
  for (double x : d.log_behaviour_epoch) min_log_b = std::min(min_log_b, x);
  REQUIRE(min_log_b < -1000.0);
  engine::RandomStream s(5, {});
  PoemConfig config;
  config.max_iterations = 25;
  config.tolerance = 0.0;
  const PoemResult r = run_poem(d, sample_joint_controller(d.shapes(std::vector<int>{3}), s), config);
  for (std::size_t i = 0; i < r.log_objective.size(); ++i) {
    CHECK(std::isfinite(r.log_objective[i]));
    if (i > 0) CHECK(r.log_objective[i] >= r.log_objective[i - 1] - 1e-12 * std::abs(r.log_objective[i - 1]));
  }
  CHECK(all_finite(r.controller));
  CHECK_NOTHROW(validate(r.controller));
  // The counts themselves.
  EStep e_step(d, d.shapes(std::vector<int>{3}), 4);
  engine::ThreadPool pool(1);
  const ExpectedCounts& counts = e_step.run(r.controller, pool);
  CHECK(std::isfinite(counts.log_scale));
  for (const auto& a : counts.agents) {
    CHECK(a.mu.allFinite());
    CHECK(a.delta.allFinite());
    CHECK(a.lambda.allFinite());
    CHECK(a.lambda.sum() > 0.0);
  }
  const OffPolicyValue v = evaluate_off_policy(d, r.controller);
  CHECK(std::isfinite(v.log_abs_value));
  CHECK(std::isfinite(v.effective_sample_size));
  CHECK(v.contribution_ess >= 1.0);
}

TEST_CASE("PoEM rejects controllers that do not fit the data", "[poem]") {
  const LearningData d = prepare(synthetic_dataset({2, 3, 3, 3, 2, 0.5, 0.9, 1}, 5));
  engine::RandomStream s(1, {});
  JointController jc = sample_joint_controller(d.shapes(std::vector<int>{2}), s);
  jc.agents[0] = sample_controller({2, 4, 3}, s);
  CHECK_THROWS_WITH(run_poem(d, jc), Catch::Contains("agent 0") && Catch::Contains("observations"));
  PoemConfig bad;
  bad.max_iterations = -1;
  CHECK_THROWS_AS(run_poem(d, sample_joint_controller(d.shapes(std::vector<int>{2}), s), bad), std::invalid_argument);
}
