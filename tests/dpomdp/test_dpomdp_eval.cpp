// Exact evaluation against closed forms and brute-force enumeration, Monte Carlo against the
// exact value, and the episodes the collector writes (timing, start observation, behaviour
// probabilities checked against an independent enumeration of the controller's nodes).
#include <cmath>
#include <functional>
#include <string>

#include <catch2/catch.hpp>

#include "tests/dpomdp/dpomdp_test_paths.hpp"
#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "learning/epoch_view.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"
#include "models/dpomdp/dpomdp_model.hpp"

using experiments::dpomdp::exact_value;
using models::dpomdp::load_dpomdp;
using models::dpomdp::Model;

using dpomdp_test::kData;
using dpomdp_test::kProblems;
using dpomdp_test::sz;

namespace {


learning::JointController always(const Model& m, int action) {
  learning::JointController j;
  for (int n = 0; n < m.agents(); ++n) {
    learning::Controller c(learning::ControllerShape{1, m.observations(n) + 1, m.actions(n)});
    c.lambda0.setZero();
    c.lambda.setZero();
    c.lambda0(0, action) = 1.0;
    c.lambda.col(action).setOnes();
    j.agents.push_back(c);
  }
  return j;
}

learning::JointController random_controller(const Model& m, int nodes, std::uint64_t seed) {
  std::vector<learning::ControllerShape> shapes;
  for (int n = 0; n < m.agents(); ++n) shapes.push_back({nodes, m.observations(n) + 1, m.actions(n)});
  engine::RandomStream stream(seed);
  return learning::sample_joint_controller(shapes, stream);
}

// sum_{t < h} gamma^t r_t by enumerating every (state, node, action, next state, observation,
// next node) path and its probability, with the realized rewards R(s, a, s', o).
double brute_force(const Model& m, const learning::JointController& c, double gamma, int h) {
  const int N = m.agents();
  std::vector<int> q(sz(N)), o(sz(N)), a(sz(N)), q2(sz(N)), o2(sz(N));
  std::function<double(int, int, std::vector<int>&, std::vector<int>&)> go = [&](int t, int s, std::vector<int>& nodes,
                                                                                std::vector<int>& obs) -> double {
    if (t == h) return 0.0;
    double total = 0.0;
    for (int ja = 0; ja < m.joint_actions(); ++ja) {
      m.split_joint_action(ja, a);
      double pa = 1.0;
      for (int n = 0; n < N; ++n) {
        const auto& cn = c.agents[sz(n)];
        pa *= t == 0 ? cn.lambda0(nodes[sz(n)], a[sz(n)]) : cn.lambda_at(nodes[sz(n)], obs[sz(n)], a[sz(n)]);
      }
      if (pa == 0.0) continue;
      for (int s2 = 0; s2 < m.states(); ++s2) {
        const double pt = m.transition[sz(ja)](s, s2);
        if (pt == 0.0) continue;
        for (int jo = 0; jo < m.joint_observations(); ++jo) {
          const double po = m.observation[sz(ja)](s2, jo);
          if (po == 0.0) continue;
          const double w = pa * pt * po;
          total += w * std::pow(gamma, t) * m.step_reward(ja, s, s2, jo);
          if (t + 1 == h) continue;
          std::vector<int> next_obs(sz(N));
          m.split_joint_observation(jo, next_obs);
          // every joint next node
          std::vector<int> next(sz(N), 0);
          while (true) {
            double pq = 1.0;
            for (int n = 0; n < N; ++n) pq *= c.agents[sz(n)].delta_at(nodes[sz(n)], next_obs[sz(n)], next[sz(n)]);
            if (pq != 0.0) total += w * pq * go(t + 1, s2, next, next_obs);
            int k = N - 1;
            while (k >= 0 && ++next[sz(k)] == c.agents[sz(k)].nodes()) next[sz(k--)] = 0;
            if (k < 0) break;
          }
        }
      }
    }
    return total;
  };
  double value = 0.0;
  for (int s = 0; s < m.states(); ++s) {
    if (m.start[s] == 0.0) continue;
    std::vector<int> nodes(sz(N), 0), start_obs(sz(N));
    for (int n = 0; n < N; ++n) start_obs[sz(n)] = m.observations(n);
    while (true) {
      double pq = m.start[s];
      for (int n = 0; n < N; ++n) pq *= c.agents[sz(n)].mu[nodes[sz(n)]];
      if (pq != 0.0) value += pq * go(0, s, nodes, start_obs);
      int k = N - 1;
      while (k >= 0 && ++nodes[sz(k)] == c.agents[sz(k)].nodes()) nodes[sz(k--)] = 0;
      if (k < 0) break;
    }
  }
  return value;
}

}  // namespace

TEST_CASE("DecTiger, always listen: -2 per step", "[dpomdp][exact]") {
  const Model m = load_dpomdp(kProblems + "dectiger.dpomdp");
  const auto listen = always(m, 0);
  CHECK(std::abs(exact_value(m, listen, 0.9, 0).value - (-2.0 / (1 - 0.9))) < 1e-12);
  CHECK(std::abs(exact_value(m, listen, 0.95, 0).value - (-2.0 / (1 - 0.95))) < 1e-12);
  const auto sparse = exact_value(m, listen, 0.9, 0, 0);
  CHECK(sparse.sparse);
  CHECK(std::abs(sparse.value - (-20.0)) < 1e-12);
  CHECK(std::abs(exact_value(m, listen, 1.0, 7).value - (-14.0)) < 1e-12);
  CHECK(std::abs(exact_value(m, listen, 0.9, 5).value - (-2.0 * (1 - std::pow(0.9, 5)) / (1 - 0.9))) < 1e-12);
  CHECK(std::abs(exact_value(m, listen, 1.0, 1).value - (-2.0)) < 1e-12);
  // Both agents open the left door at once, forever: (20 - 50) / 2 per step (the reset is uniform).
  CHECK(std::abs(exact_value(m, always(m, 1), 0.9, 0).value - (-15.0 / (1 - 0.9))) < 1e-12);
  CHECK_THROWS_AS(exact_value(m, listen, 1.0, 0), std::invalid_argument);
}

TEST_CASE("exact values equal brute-force enumeration on random controllers", "[dpomdp][exact]") {
  for (const std::string& file : {kProblems + "dectiger.dpomdp", kData + "forms.dpomdp", kProblems + "broadcast.dpomdp"}) {
    const Model m = load_dpomdp(file);
    for (std::uint64_t seed : {1u, 2u}) {
      const auto c = random_controller(m, 2, seed);
      for (int h = 1; h <= 3; ++h) {
        INFO(file << " seed " << seed << " h " << h);
        const double brute = brute_force(m, c, 0.9, h);
        const double exact = exact_value(m, c, 0.9, h).value;
        CHECK(std::abs(exact - brute) <= 1e-11 * std::max(1.0, std::abs(brute)));
      }
    }
  }
}

TEST_CASE("infinite horizon: dense LU, SparseLU and long backward induction agree", "[dpomdp][exact]") {
  for (const std::string& file : {kData + "forms.dpomdp", kProblems + "meeting2x2.dpomdp"}) {
    const Model m = load_dpomdp(file);
    const auto c = random_controller(m, 2, 7);
    const auto dense = exact_value(m, c, 0.9, 0);
    const auto sparse = exact_value(m, c, 0.9, 0, 0);
    CHECK_FALSE(dense.sparse);
    CHECK(sparse.sparse);
    CHECK(std::abs(dense.value - sparse.value) < 1e-10);
    const double finite = exact_value(m, c, 0.9, 400).value;  // 0.9^400 max|R| / 0.1 < 1e-16
    CHECK(std::abs(dense.value - finite) < 1e-10);
  }
}

TEST_CASE("on-policy Monte Carlo is within 3 standard errors of the exact value", "[dpomdp][exact]") {
  engine::ThreadPool pool(1);
  for (const std::string& file : {kProblems + "dectiger.dpomdp", kProblems + "broadcast.dpomdp", kData + "forms.dpomdp"}) {
    const Model m = load_dpomdp(file);
    const auto c = random_controller(m, 2, 11);
    const double exact = exact_value(m, c, 0.9, 10).value;
    const auto mc = experiments::dpomdp::on_policy_value(m, c, 0.9, 10, 4000, 5, pool);
    INFO(file << ": exact " << exact << ", MC " << mc.mean << " +- " << mc.se);
    CHECK(mc.se > 0.0);
    CHECK(std::abs(mc.mean - exact) < 3.0 * mc.se);
  }
}

TEST_CASE("collected episodes: timing, the start observation and the reward epochs", "[dpomdp][collect]") {
  const Model m = load_dpomdp(kProblems + "dectiger.dpomdp");
  engine::ThreadPool pool(2);
  experiments::dpomdp::CollectOptions o;
  o.horizon = 4;
  o.discount = 0.9;
  o.episodes = 30;
  o.seed = 3;
  const auto data = experiments::dpomdp::collect_dataset(m, o, pool);
  engine::ThreadPool one(1);
  CHECK(experiments::dpomdp::collect_dataset(m, o, one).episodes == data.episodes);  // independent of threads
  REQUIRE(data.header.agents.size() == 2u);
  CHECK(data.header.agents[0].observations == 3);  // hear-left, hear-right, start
  CHECK(data.header.gamma == 0.9);
  for (const auto& e : data.episodes) {
    REQUIRE(e.decisions.size() == 8u);
    REQUIRE(e.rewards.size() == 4u);
    for (std::size_t i = 0; i < 8; ++i) {
      CHECK(e.decisions[i].time == static_cast<double>(i / 2));
      CHECK(e.decisions[i].agent == static_cast<int>(i % 2));
      CHECK(e.decisions[i].probability == 1.0 / 3);
      CHECK((i < 2 ? e.decisions[i].observation == 2 : e.decisions[i].observation < 2));
    }
    const auto view = learning::make_epoch_view(e, 2, 0.9);
    REQUIRE(view.epochs() == 4u);
    double ret = 0.0;
    for (int t = 0; t < 4; ++t) {
      CHECK(e.rewards[sz(t)].time == t + 1.0);
      // The reward of step t goes to epoch t, discounted by one step.
      CHECK(view.reward[sz(t)] == Approx(0.9 * e.rewards[sz(t)].value).epsilon(1e-14));
      ret += std::pow(0.9, t) * e.rewards[sz(t)].value;
    }
    CHECK(view.value(0.9) == Approx(0.9 * ret).epsilon(1e-13));
  }
}

TEST_CASE("the mixed behaviour policy records the exact mixture probability", "[dpomdp][collect]") {
  const Model m = load_dpomdp(kProblems + "dectiger.dpomdp");
  const auto c = random_controller(m, 2, 21);
  engine::ThreadPool pool(1);
  experiments::dpomdp::CollectOptions o;
  o.horizon = 4;
  o.discount = 0.9;
  o.episodes = 10;
  o.policy = "mixed";
  o.mix = 0.6;
  o.controller = std::make_shared<const learning::JointController>(c);
  const auto data = experiments::dpomdp::collect_dataset(m, o, pool);
  CHECK(data.header.rho == 0.6);
  // p(m_0..m_j | o_1..o_j) by enumerating the node sequences, with the mixed rows 0.6 lambda + 0.4 / 3.
  auto sequence_probability = [&](const learning::Controller& cn, const std::vector<int>& obs,
                                  const std::vector<int>& act, std::size_t upto) {
    const int Q = cn.nodes();
    double total = 0.0;
    const std::size_t len = upto + 1;
    std::vector<int> nodes(len, 0);
    while (true) {
      double p = cn.mu[nodes[0]] * (0.6 * cn.lambda0(nodes[0], act[0]) + 0.4 / 3);
      for (std::size_t i = 1; i < len; ++i)
        p *= cn.delta_at(nodes[i - 1], obs[i], nodes[i]) * (0.6 * cn.lambda_at(nodes[i], obs[i], act[i]) + 0.4 / 3);
      total += p;
      std::size_t k = len;
      while (k > 0 && ++nodes[k - 1] == Q) nodes[--k] = 0;
      if (k == 0) break;
    }
    return total;
  };
  int checked = 0;
  for (const auto& e : data.episodes)
    for (int n = 0; n < 2; ++n) {
      std::vector<int> obs, act;
      std::vector<double> prob;
      for (const auto& d : e.decisions)
        if (d.agent == n) {
          obs.push_back(d.observation);
          act.push_back(d.action);
          prob.push_back(d.probability);
        }
      double previous = 1.0;
      for (std::size_t j = 0; j < obs.size(); ++j) {
        const double joint = sequence_probability(c.agents[sz(n)], obs, act, j);
        CHECK(prob[j] == Approx(joint / previous).epsilon(1e-12));
        previous = joint;
        ++checked;
      }
    }
  CHECK(checked == 80);
}

TEST_CASE("off-policy eq. 1 on collected data, rescaled, estimates the exact value", "[dpomdp][collect]") {
  const Model m = load_dpomdp(kProblems + "dectiger.dpomdp");
  engine::ThreadPool pool(1);
  experiments::dpomdp::CollectOptions o;
  o.horizon = 3;
  o.discount = 0.9;
  // On-policy data of always-listen: every weight is 1 and every return is the closed form.
  const auto listen = always(m, 0);
  o.policy = "mixed";
  o.mix = 1.0;
  o.controller = std::make_shared<const learning::JointController>(listen);
  o.episodes = 50;
  const auto on = learning::evaluate_off_policy(learning::prepare(experiments::dpomdp::collect_dataset(m, o, pool)), listen);
  CHECK(std::abs(on.value / 0.9 - exact_value(m, listen, 0.9, 3).value) < 1e-12);
  CHECK(on.effective_sample_size == Approx(50.0));
  // Uniform random data, a random controller: the per-episode terms X_k average to the exact value.
  const auto c = random_controller(m, 2, 5);
  o.policy = "random";
  o.controller.reset();
  o.episodes = 3000;
  const auto data = experiments::dpomdp::collect_dataset(m, o, pool);
  std::vector<double> x;
  for (std::size_t k = 0; k < data.episodes.size(); ++k)
    x.push_back(learning::evaluate_off_policy(learning::prepare(learning::slice(data, k, k + 1)), c).value / 0.9);
  const auto s = experiments::summarize(x);
  const double exact = exact_value(m, c, 0.9, 3).value;
  INFO("exact " << exact << ", off-policy " << s.mean << " +- " << s.se);
  CHECK(std::abs(s.mean - exact) < 3.0 * s.se);
  CHECK(learning::evaluate_off_policy(learning::prepare(data), c).value / 0.9 == Approx(s.mean).epsilon(1e-9));
}

TEST_CASE("controllers that do not fit the problem are refused", "[dpomdp][exact]") {
  const Model m = load_dpomdp(kProblems + "dectiger.dpomdp");
  auto c = always(m, 0);
  c.agents[0] = learning::Controller(learning::ControllerShape{1, 2, 3});  // |O_n| without "start"
  CHECK_THROWS_WITH(exact_value(m, c, 0.9, 0), Catch::Contains("the problem needs 3 (|O_n| + 1, with 'start')"));
  CHECK_THROWS_WITH(exact_value(m, random_controller(m, 100, 1), 0.9, 0), Catch::Contains("too many"));
  c.agents.pop_back();
  CHECK_THROWS_WITH(exact_value(m, c, 0.9, 0), Catch::Contains("the controller has 1 agents, the problem 2"));
}
