// The optimal finite-horizon value by exhaustive search (models/dpomdp/optimal_value): against an
// independent enumeration of every joint policy tree evaluated path by path with the realized
// rewards, and against the optimal values the literature reports for the standard problems.
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/dpomdp/dpomdp_test_paths.hpp"
#include "engine/random_stream.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "learning/controller.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/dpomdp/optimal_value.hpp"

using models::dpomdp::load_dpomdp;
using models::dpomdp::Model;
using models::dpomdp::optimal_value;

using dpomdp_test::kData;
using dpomdp_test::kProblems;
using dpomdp_test::sz;

namespace {


std::size_t tree_nodes(int observations, int horizon) {
  std::size_t total = 0, width = 1;
  for (int t = 0; t < horizon; ++t, width *= sz(observations)) total += width;
  return total;
}

// E[sum_t gamma^t r_t] of deterministic policy trees, by enumerating every (state, joint
// observation) path with the realized rewards R(s, a, s', o). Tree nodes: history length first,
// then the observations in mixed radix (the first one most significant), as optimal_value numbers them.
double evaluate_trees(const Model& m, const std::vector<std::vector<int>>& trees, int h, double gamma) {
  const int N = m.agents();
  std::vector<std::size_t> level_start(sz(N));
  std::function<double(int, int, std::vector<std::size_t>&)> go = [&](int t, int s,
                                                                       std::vector<std::size_t>& own) -> double {
    if (t == h) return 0.0;
    std::vector<int> a(sz(N));
    for (int n = 0; n < N; ++n) {
      const std::size_t offset = tree_nodes(m.observations(n), t);
      a[sz(n)] = trees[sz(n)][offset + own[sz(n)]];
    }
    const int ja = m.joint_action(a);
    double total = 0.0;
    std::vector<int> o(sz(N));
    for (int s2 = 0; s2 < m.states(); ++s2) {
      const double pt = m.transition[sz(ja)](s, s2);
      if (pt == 0.0) continue;
      for (int jo = 0; jo < m.joint_observations(); ++jo) {
        const double po = m.observation[sz(ja)](s2, jo);
        if (po == 0.0) continue;
        m.split_joint_observation(jo, o);
        std::vector<std::size_t> next(sz(N));
        for (int n = 0; n < N; ++n) next[sz(n)] = own[sz(n)] * sz(m.observations(n)) + sz(o[sz(n)]);
        total += pt * po * (m.step_reward(ja, s, s2, jo) + gamma * go(t + 1, s2, next));
      }
    }
    return total;
  };
  double v = 0.0;
  for (int s = 0; s < m.states(); ++s) {
    if (m.start(s) == 0.0) continue;
    std::vector<std::size_t> own(sz(N), 0);
    v += m.start(s) * go(0, s, own);
  }
  return v;
}

// The maximum of evaluate_trees over every joint policy (all agents enumerated).
double brute_force_optimum(const Model& m, int h, double gamma) {
  const int N = m.agents();
  std::vector<std::vector<int>> trees(sz(N));
  for (int n = 0; n < N; ++n) trees[sz(n)].assign(tree_nodes(m.observations(n), h), 0);
  double best = -std::numeric_limits<double>::infinity();
  while (true) {
    best = std::max(best, evaluate_trees(m, trees, h, gamma));
    int n = 0;
    std::size_t k = 0;
    while (n < N) {
      if (k == trees[sz(n)].size()) {
        ++n;
        k = 0;
        continue;
      }
      if (++trees[sz(n)][k] < m.actions(n)) break;
      trees[sz(n)][k++] = 0;
    }
    if (n == N) return best;
  }
}

// A random 3-agent problem (2 states, 2 actions and 2 observations each) with rewards that
// depend on the end state and the joint observation.
Model random_three_agent_model(std::uint64_t seed) {
  engine::RandomStream rng(seed);
  Model m;
  m.name = "random3";
  m.agent_names = {"a", "b", "c"};
  m.state_names = {"s0", "s1"};
  m.start = Eigen::VectorXd(2);
  m.start << 0.3, 0.7;
  m.action_names.assign(3, {"x", "y"});
  m.observation_names.assign(3, {"p", "q"});
  const int JA = 8, JO = 8, S = 2;
  // Fills row `row` of `to` with a random distribution (entries at least 0.05 before normalizing).
  auto random_row = [&](models::dpomdp::RowMatrix& to, int row) {
    double total = 0.0;
    for (int i = 0; i < to.cols(); ++i) total += (to(row, i) = rng.uniform01() + 0.05);
    for (int i = 0; i < to.cols(); ++i) to(row, i) /= total;
  };
  for (int ja = 0; ja < JA; ++ja) {
    models::dpomdp::RowMatrix T(S, S), O(S, JO);
    for (int s = 0; s < S; ++s) random_row(T, s);
    for (int s = 0; s < S; ++s) random_row(O, s);
    m.transition.push_back(T);
    m.observation.push_back(O);
  }
  m.reward_full.resize(sz(JA * S * S * JO));
  for (auto& r : m.reward_full) r = rng.uniform(-5.0, 5.0);
  m.reward = models::dpomdp::RowMatrix::Zero(JA, S);
  for (int ja = 0; ja < JA; ++ja)
    for (int s = 0; s < S; ++s)
      for (int s2 = 0; s2 < S; ++s2)
        for (int jo = 0; jo < JO; ++jo)
          m.reward(ja, s) += m.transition[sz(ja)](s, s2) * m.observation[sz(ja)](s2, jo) * m.step_reward(ja, s, s2, jo);
  return m;
}

}  // namespace

TEST_CASE("optimal value: exhaustive best-response search equals enumerating every joint policy", "[dpomdp][optimal]") {
  struct Case {
    std::string file;
    int horizon;
    double gamma;
  };
  for (const auto& c : {Case{kProblems + "dectiger.dpomdp", 2, 1.0}, Case{kProblems + "dectiger.dpomdp", 2, 0.9},
                        Case{kProblems + "broadcast.dpomdp", 3, 1.0}, Case{kData + "forms.dpomdp", 3, 0.95},
                        Case{kProblems + "meeting2x2.dpomdp", 1, 1.0}}) {
    const Model m = load_dpomdp(c.file);
    const auto found = optimal_value(m, c.horizon, c.gamma);
    INFO(c.file << " H = " << c.horizon);
    CHECK(found.value == Approx(brute_force_optimum(m, c.horizon, c.gamma)).epsilon(0).margin(1e-12));
    // The returned trees achieve the value.
    CHECK(evaluate_trees(m, found.trees, c.horizon, c.gamma) == Approx(found.value).epsilon(0).margin(1e-12));
  }
  // The trees found at a depth where the last agent's later choices depend on its first one.
  for (const auto& c : {Case{kProblems + "dectiger.dpomdp", 3, 1.0}, Case{kProblems + "broadcast.dpomdp", 4, 0.9}}) {
    const Model m = load_dpomdp(c.file);
    const auto found = optimal_value(m, c.horizon, c.gamma);
    INFO(c.file << " H = " << c.horizon);
    CHECK(evaluate_trees(m, found.trees, c.horizon, c.gamma) == Approx(found.value).epsilon(0).margin(1e-12));
  }
  const Model three = random_three_agent_model(7);
  for (int h : {1, 2}) {
    const auto found = optimal_value(three, h, 0.8);
    CHECK(found.value == Approx(brute_force_optimum(three, h, 0.8)).epsilon(0).margin(1e-12));
    CHECK(evaluate_trees(three, found.trees, h, 0.8) == Approx(found.value).epsilon(0).margin(1e-12));
    CHECK(found.policies_enumerated == (h == 1 ? 4u : 64u));  // (2^nodes)^2, nodes = 1 or 1 + 2
  }
}

// The optimal values of the finite-horizon (undiscounted) problems reported by the MADP
// Toolbox's benchmark page (masplan.org, "Optimal values for Finite-Horizon Dec-POMDPs", six
// decimals): reproducing them checks our problem files and model semantics against the field's.
TEST_CASE("optimal value: Dec-Tiger and the broadcast channel reproduce the literature's optima", "[dpomdp][optimal]") {
  const Model tiger = load_dpomdp(kProblems + "dectiger.dpomdp");
  CHECK(optimal_value(tiger, 2, 1.0).value == Approx(-4.0).epsilon(0).margin(1e-9));
  CHECK(optimal_value(tiger, 3, 1.0).value == Approx(5.190812).epsilon(0).margin(1e-6));
  const Model broadcast = load_dpomdp(kProblems + "broadcast.dpomdp");
  CHECK(optimal_value(broadcast, 2, 1.0).value == Approx(2.0).epsilon(0).margin(1e-9));
  CHECK(optimal_value(broadcast, 3, 1.0).value == Approx(2.99).epsilon(0).margin(1e-9));
  CHECK(optimal_value(broadcast, 4, 1.0).value == Approx(3.89).epsilon(0).margin(1e-9));
}

TEST_CASE("optimal value: no learned-size controller beats the optimum over its horizon", "[dpomdp][optimal]") {
  for (const std::string& file : {kProblems + "dectiger.dpomdp", kProblems + "broadcast.dpomdp"}) {
    const Model m = load_dpomdp(file);
    const double optimum = optimal_value(m, 3, 1.0).value;
    engine::RandomStream stream(11);
    for (int k = 0; k < 20; ++k) {
      std::vector<learning::ControllerShape> shapes;
      for (int n = 0; n < m.agents(); ++n) shapes.push_back({1 + k % 3, m.observations(n) + 1, m.actions(n)});
      const auto c = learning::sample_joint_controller(shapes, stream);
      CHECK(experiments::dpomdp::exact_value(m, c, 1.0, 3).value <= optimum + 1e-12);
    }
  }
}

TEST_CASE("optimal value: a search too large to finish is refused with its size", "[dpomdp][optimal]") {
  const Model tiger = load_dpomdp(kProblems + "dectiger.dpomdp");
  CHECK(models::dpomdp::enumerated_policies(tiger, 4) == 14348907u);  // 3^(1 + 2 + 4 + 8)
  try {
    optimal_value(tiger, 4, 1.0, 1000000);
    FAIL("expected a refusal");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Matchers::Contains("14348907 policies"));
  }
  CHECK_THROWS_AS(optimal_value(tiger, 0, 1.0), std::invalid_argument);
  CHECK(models::dpomdp::enumerated_policies(tiger, 200) == std::numeric_limits<std::uint64_t>::max());
}
