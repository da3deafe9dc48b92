// The E-step and eq. 1 against brute-force enumeration of all joint node paths, in long double.
#include <cmath>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/e_step.hpp"
#include "learning/epoch_view.hpp"
#include "learning/off_policy.hpp"
#include "tests/learning/synthetic.hpp"

using namespace learning;
using learning::testing::SyntheticSpec;
using learning::testing::synthetic_dataset;

namespace {

using LD = long double;

// Counts over the full observation range, in long double.
struct BruteCounts {
  std::vector<LD> mu, lambda0, delta, lambda;  // [q], [q][m], [q][o][q'], [q'][o][m]
};

struct Brute {
  LD objective = 0;  // sum_{k,e} rt prod_n L_n
  LD value = 0;      // eq. 1
  std::vector<BruteCounts> counts;
};

// p(m_{0:j}, q_{0:j}) of one agent along a node path, for every prefix j.
std::vector<LD> path_probabilities(const Controller& c, const std::vector<int>& obs, const std::vector<int>& act,
                                   const std::vector<int>& path) {
  std::vector<LD> p(path.size());
  LD x = static_cast<LD>(c.mu(path[0])) * c.lambda0(path[0], act[0]);
  p[0] = x;
  for (std::size_t j = 1; j < path.size(); ++j) {
    x *= static_cast<LD>(c.delta_at(path[j - 1], obs[j], path[j])) * c.lambda_at(path[j], obs[j], act[j]);
    p[j] = x;
  }
  return p;
}

Brute brute_force(const Dataset& data, const JointController& jc) {
  const int N = static_cast<int>(data.header.agents.size());
  const double gamma = data.header.gamma;
  Brute out;
  for (const auto& c : jc.agents) {
    const auto Q = static_cast<std::size_t>(c.nodes()), O = static_cast<std::size_t>(c.observations()),
               M = static_cast<std::size_t>(c.actions());
    out.counts.push_back({std::vector<LD>(Q), std::vector<LD>(Q * M), std::vector<LD>(Q * O * Q),
                          std::vector<LD>(Q * O * M)});
  }
  std::vector<EpochView> views;
  LD r_min = 1e300L;
  for (const auto& e : data.episodes) {
    views.push_back(make_epoch_view(e, N, gamma));
    for (double r : views.back().reward) r_min = std::min<LD>(r_min, r);
  }
  for (std::size_t k = 0; k < data.episodes.size(); ++k) {
    const auto& ep = data.episodes[k];
    const EpochView& v = views[k];
    std::vector<std::vector<int>> obs(static_cast<std::size_t>(N)), act(static_cast<std::size_t>(N));
    std::vector<std::vector<LD>> cum_b(static_cast<std::size_t>(N));
    for (int n = 0; n < N; ++n) {
      LD b = 1;
      for (int i : v.agent_decisions[static_cast<std::size_t>(n)]) {
        const auto& d = ep.decisions[static_cast<std::size_t>(i)];
        obs[static_cast<std::size_t>(n)].push_back(d.observation);
        act[static_cast<std::size_t>(n)].push_back(d.action);
        b *= d.probability;
        cum_b[static_cast<std::size_t>(n)].push_back(b);
      }
    }
    for (std::size_t e = 0; e < v.epochs(); ++e) {
      LD B = 1;
      std::vector<int> len(static_cast<std::size_t>(N));
      for (int n = 0; n < N; ++n) {
        const int j = v.last_decision(e, n);
        len[static_cast<std::size_t>(n)] = j + 1;
        if (j >= 0) B *= cum_b[static_cast<std::size_t>(n)][static_cast<std::size_t>(j)];
      }
      const LD disc = std::pow(static_cast<LD>(gamma), static_cast<LD>(v.time[e]));
      const LD rt = disc * (static_cast<LD>(v.reward[e]) - r_min) / B;
      // Enumerate every joint node path (odometer over all agents' prefixes).
      std::size_t total = 0;
      for (int n = 0; n < N; ++n) total += static_cast<std::size_t>(len[static_cast<std::size_t>(n)]);
      std::vector<int> digits(total, 0);
      LD L_joint = 0;
      for (;;) {
        LD p = 1;
        std::size_t off = 0;
        std::vector<std::vector<int>> paths(static_cast<std::size_t>(N));
        for (int n = 0; n < N; ++n) {
          const auto un = static_cast<std::size_t>(n);
          paths[un].assign(digits.begin() + static_cast<std::ptrdiff_t>(off),
                           digits.begin() + static_cast<std::ptrdiff_t>(off + static_cast<std::size_t>(len[un])));
          off += static_cast<std::size_t>(len[un]);
          if (len[un] > 0) p *= path_probabilities(jc.agents[un], obs[un], act[un], paths[un]).back();
        }
        L_joint += p;
        const LD term = rt * p;
        for (int n = 0; n < N; ++n) {
          const auto un = static_cast<std::size_t>(n);
          if (len[un] == 0) continue;
          const Controller& c = jc.agents[un];
          const auto Q = static_cast<std::size_t>(c.nodes()), O = static_cast<std::size_t>(c.observations()),
                     M = static_cast<std::size_t>(c.actions());
          auto& bc = out.counts[un];
          const auto& q = paths[un];
          bc.mu[static_cast<std::size_t>(q[0])] += term;
          bc.lambda0[static_cast<std::size_t>(q[0]) * M + static_cast<std::size_t>(act[un][0])] += term;
          for (std::size_t j = 1; j < q.size(); ++j) {
            const auto o = static_cast<std::size_t>(obs[un][j]);
            bc.delta[(static_cast<std::size_t>(q[j - 1]) * O + o) * Q + static_cast<std::size_t>(q[j])] += term;
            bc.lambda[(static_cast<std::size_t>(q[j]) * O + o) * M + static_cast<std::size_t>(act[un][j])] += term;
          }
        }
        // Next joint path.
        std::size_t i = 0;
        off = 0;
        int n = 0;
        for (; i < total; ++i) {
          while (static_cast<int>(i) >= static_cast<int>(off) + len[static_cast<std::size_t>(n)]) {
            off += static_cast<std::size_t>(len[static_cast<std::size_t>(n)]);
            ++n;
          }
          if (++digits[i] < jc.agents[static_cast<std::size_t>(n)].nodes()) break;
          digits[i] = 0;
        }
        if (i == total) break;
      }
      out.objective += rt * L_joint;
      out.value += disc * static_cast<LD>(v.reward[e]) * L_joint / B;
    }
  }
  out.value /= static_cast<LD>(data.episodes.size());
  return out;
}

void check_close(double got, LD want, LD scale, const char* what) {
  INFO(what << ": got " << got << " want " << static_cast<double>(want));
  CHECK(std::abs(static_cast<LD>(got) - want) <= 1e-12L * std::max(std::abs(want), scale * 1e-30L));
}

void compare(const Dataset& data, const JointController& jc, int chunks) {
  const LearningData d = prepare(data);
  std::vector<ControllerShape> shapes;
  for (const auto& c : jc.agents) shapes.push_back(c.shape);
  EStep e_step(d, shapes, chunks, 1);
  REQUIRE(e_step.chunk_count() == std::min<std::size_t>(static_cast<std::size_t>(chunks), data.episodes.size()));
  engine::ThreadPool pool(2);
  const ExpectedCounts& r = e_step.run(jc, pool);
  const Brute b = brute_force(data, jc);
  REQUIRE(b.objective > 0);
  check_close(std::exp(r.log_objective), b.objective, b.objective, "objective");
  const LD scale = std::exp(static_cast<LD>(r.log_scale));
  for (std::size_t n = 0; n < jc.agents.size(); ++n) {
    const Controller& c = jc.agents[n];
    const auto Q = static_cast<std::size_t>(c.nodes()), O = static_cast<std::size_t>(c.observations()),
               M = static_cast<std::size_t>(c.actions());
    const auto& bc = b.counts[n];
    const auto& rc = r.agents[n];
    for (std::size_t q = 0; q < Q; ++q) {
      check_close(static_cast<double>(rc.mu(static_cast<Eigen::Index>(q)) * scale), bc.mu[q], b.objective, "mu");
      for (std::size_t m = 0; m < M; ++m)
        check_close(static_cast<double>(rc.lambda0(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(m)) * scale),
                    bc.lambda0[q * M + m], b.objective, "lambda0");
    }
    std::vector<int> slot(O, -1);
    for (std::size_t s = 0; s < d.seen_observations[n].size(); ++s)
      slot[static_cast<std::size_t>(d.seen_observations[n][s])] = static_cast<int>(s);
    for (std::size_t o = 0; o < O; ++o)
      for (std::size_t q = 0; q < Q; ++q) {
        for (std::size_t q2 = 0; q2 < Q; ++q2) {
          const LD want = bc.delta[(q * O + o) * Q + q2];
          const double got = slot[o] < 0 ? 0.0
                                         : static_cast<double>(rc.delta(slot[o] * static_cast<int>(Q) + static_cast<int>(q),
                                                                        static_cast<Eigen::Index>(q2)) * scale);
          check_close(got, want, b.objective, "delta");
        }
        for (std::size_t m = 0; m < M; ++m) {
          const LD want = bc.lambda[(q * O + o) * M + m];
          const double got = slot[o] < 0 ? 0.0
                                         : static_cast<double>(rc.lambda(slot[o] * static_cast<int>(Q) + static_cast<int>(q),
                                                                         static_cast<Eigen::Index>(m)) * scale);
          check_close(got, want, b.objective, "lambda");
        }
      }
  }
  const OffPolicyValue v = evaluate_off_policy(d, jc);
  check_close(v.value, b.value, std::abs(b.value), "eq. 1");
}

}  // namespace

TEST_CASE("E-step objective and counts equal brute-force enumeration", "[e_step]") {
  struct Case {
    SyntheticSpec spec;
    std::vector<int> nodes;
    std::size_t episodes;
  };
  const std::vector<Case> cases{
      {{2, 3, 2, 3, 2, 0.5, 0.9, 1}, {2, 3}, 4},
      {{3, 2, 3, 3, 2, 0.3, 0.95, 2}, {2, 1, 3}, 3},
      {{2, 2, 2, 4, 3, 0.7, 0.8, 3}, {3, 2}, 3},
      {{3, 3, 2, 2, 1, 0.5, 1.0, 4}, {3, 3, 3}, 5},  // duration 1 only: fully synchronous
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    DYNAMIC_SECTION("case " << i) {
      const Dataset data = synthetic_dataset(cases[i].spec, cases[i].episodes);
      const LearningData d = prepare(data);
      engine::RandomStream s(100 + i, {});
      const JointController jc = sample_joint_controller(d.shapes(cases[i].nodes), s);
      compare(data, jc, 1);
      compare(data, jc, 3);  // another partition: same values up to rounding
    }
  }
}

TEST_CASE("the E-step handles simultaneous decisions of one agent and late starters", "[e_step]") {
  Dataset data;
  data.header.gamma = 0.7;
  data.header.agents = {{"a", 3, 2}, {"b", 2, 3}};
  engine::EpisodeLog e;
  e.decisions = {{0.0, 0, 1, 0, 0.5}, {1.0, 1, 0, 2, 0.3}, {1.0, 0, 2, 1, 0.5}, {1.0, 0, 0, 1, 0.4},
                 {2.0, 1, 1, 0, 0.2}, {3.0, 0, 1, 0, 0.6}, {3.0, 1, 1, 1, 0.5}};
  e.rewards = {{0.0, 0.5}, {1.0, 2.0}, {2.5, -1.0}, {3.0, 1.5}, {5.0, 3.0}};
  engine::EpisodeLog f = e;
  f.decisions[3].action = 0;
  f.rewards[2].value = 4.0;
  data.episodes = {e, f};
  engine::RandomStream s(7, {});
  const JointController jc = sample_joint_controller(prepare(data).shapes(std::vector<int>{3}), s);
  compare(data, jc, 2);
}

TEST_CASE("renaming controller nodes leaves objective, counts and value unchanged", "[e_step]") {
  const Dataset data = synthetic_dataset({3, 4, 3, 6, 2, 0.5, 0.9, 5}, 30);
  const LearningData d = prepare(data);
  engine::RandomStream s(21, {});
  const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{3}), s);
  const std::vector<int> perm{2, 0, 1};  // node q is renamed perm[q]
  JointController renamed = jc;
  for (std::size_t n = 0; n < jc.agents.size(); ++n) {
    const Controller& c = jc.agents[n];
    Controller& r = renamed.agents[n];
    for (int q = 0; q < 3; ++q) {
      r.mu(perm[q]) = c.mu(q);
      r.lambda0.row(perm[q]) = c.lambda0.row(q);
      for (int o = 0; o < c.observations(); ++o) {
        for (int q2 = 0; q2 < 3; ++q2) r.delta_at(perm[q], o, perm[q2]) = c.delta_at(q, o, q2);
        for (int m = 0; m < c.actions(); ++m) r.lambda_at(perm[q], o, m) = c.lambda_at(q, o, m);
      }
    }
  }
  engine::ThreadPool pool(1);
  EStep a(d, d.shapes(std::vector<int>{3}), 4), b(d, d.shapes(std::vector<int>{3}), 4);
  const ExpectedCounts& ra = a.run(jc, pool);
  const ExpectedCounts& rb = b.run(renamed, pool);
  CHECK(ra.log_objective == Approx(rb.log_objective).epsilon(1e-13));
  for (std::size_t n = 0; n < jc.agents.size(); ++n)
    for (int q = 0; q < 3; ++q) {
      const double fa = ra.agents[n].mu(q) * std::exp(ra.log_scale);
      const double fb = rb.agents[n].mu(perm[q]) * std::exp(rb.log_scale);
      CHECK(fa == Approx(fb).epsilon(1e-12));
    }
  CHECK(evaluate_off_policy(d, jc).value == Approx(evaluate_off_policy(d, renamed).value).epsilon(1e-12));
  // One EM update commutes with the renaming.
  JointController ua = jc, ub = renamed;
  m_step(ra, d, ua);
  m_step(rb, d, ub);
  for (std::size_t n = 0; n < jc.agents.size(); ++n)
    for (int q = 0; q < 3; ++q)
      for (int q2 = 0; q2 < 3; ++q2)
        CHECK(ua.agents[n].delta_at(q, 1, q2) == Approx(ub.agents[n].delta_at(perm[q], 1, perm[q2])).epsilon(1e-12));
}

TEST_CASE("the E-step result does not depend on the number of threads", "[e_step]") {
  const Dataset data = synthetic_dataset({3, 4, 3, 8, 3, 0.5, 0.9, 6}, 57);
  const LearningData d = prepare(data);
  engine::RandomStream s(2, {});
  const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{4}), s);
  engine::ThreadPool one(1), two(2);
  EStep a(d, d.shapes(std::vector<int>{4}), 8, 1), b(d, d.shapes(std::vector<int>{4}), 8, 1);
  REQUIRE(a.chunk_count() == 8);
  const ExpectedCounts& ra = a.run(jc, one);
  const ExpectedCounts& rb = b.run(jc, two);
  CHECK(ra.log_objective == rb.log_objective);
  for (std::size_t n = 0; n < ra.agents.size(); ++n) {
    CHECK(ra.agents[n].delta == rb.agents[n].delta);
    CHECK(ra.agents[n].lambda == rb.agents[n].lambda);
    CHECK(ra.agents[n].mu == rb.agents[n].mu);
  }
}
