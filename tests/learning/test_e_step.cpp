// The E-step and eq. 1 against brute-force enumeration of all joint node paths, in long double.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/e_step.hpp"
#include "learning/m_step.hpp"
#include "learning/epoch_view.hpp"
#include "learning/forward.hpp"
#include "learning/off_policy.hpp"
#include "learning/reward_weights.hpp"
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

// The learning variants (docs/learning.md, "Learning variants"): rt with the chosen weights, terms rt (prod_n L_n)^P.
struct Variant {
  long double temper = 1;                // P
  RewardWeights weights = RewardWeights::paper;
  long double clip = -1;                 // c for clipped; < 0: the Ionides rule, computed here
};

// 1 / prod_n B_n(j_n(e)) for every epoch of every episode, in long double.
std::vector<LD> inverse_behaviour(const Dataset& data) {
  const int N = static_cast<int>(data.header.agents.size());
  std::vector<LD> w;
  for (const auto& ep : data.episodes) {
    const EpochView v = make_epoch_view(ep, N, data.header.gamma);
    for (std::size_t e = 0; e < v.epochs(); ++e) {
      LD B = 1;
      for (int n = 0; n < N; ++n) {
        const int j = v.last_decision(e, n);
        for (int i = 0; i <= j; ++i)
          B *= ep.decisions[static_cast<std::size_t>(v.agent_decisions[static_cast<std::size_t>(n)][static_cast<std::size_t>(i)])]
                   .probability;
      }
      w.push_back(1 / B);
    }
  }
  return w;
}

// sqrt(K) * the mean of the per-epoch weights 1 / prod B over all epochs (Ionides 2008).
LD ionides_clip(const Dataset& data) {
  const std::vector<LD> w = inverse_behaviour(data);
  LD sum = 0;
  for (LD x : w) sum += x;
  return std::sqrt(static_cast<LD>(data.episodes.size())) * sum / static_cast<LD>(w.size());
}

Brute brute_force(const Dataset& data, const JointController& jc, const Variant& variant = {}) {
  const LD clip = variant.clip >= 0 ? variant.clip : ionides_clip(data);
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
      const LD inv_b = variant.weights == RewardWeights::paper     ? 1 / B
                       : variant.weights == RewardWeights::clipped ? std::min(1 / B, clip)
                                                                   : LD(1);
      const LD rt = disc * (static_cast<LD>(v.reward[e]) - r_min) * inv_b;
      // The posterior-weighted path counts of this sub-episode, p(path, m), collected first; the
      // sub-episode's term rt L^P then weights its posterior p(path, m) / L: a factor rt L^(P - 1).
      std::vector<BruteCounts> sub = out.counts;
      for (auto& bc : sub)
        for (auto* x : {&bc.mu, &bc.lambda0, &bc.delta, &bc.lambda}) std::fill(x->begin(), x->end(), LD(0));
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
        const LD term = p;
        for (int n = 0; n < N; ++n) {
          const auto un = static_cast<std::size_t>(n);
          if (len[un] == 0) continue;
          const Controller& c = jc.agents[un];
          const auto Q = static_cast<std::size_t>(c.nodes()), O = static_cast<std::size_t>(c.observations()),
                     M = static_cast<std::size_t>(c.actions());
          auto& bc = sub[un];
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
      if (L_joint > 0) {
        const LD f = rt * std::pow(L_joint, variant.temper - 1);
        for (std::size_t n = 0; n < out.counts.size(); ++n) {
          auto& to = out.counts[n];
          const auto& from = sub[n];
          for (std::size_t i = 0; i < to.mu.size(); ++i) to.mu[i] += f * from.mu[i];
          for (std::size_t i = 0; i < to.lambda0.size(); ++i) to.lambda0[i] += f * from.lambda0[i];
          for (std::size_t i = 0; i < to.delta.size(); ++i) to.delta[i] += f * from.delta[i];
          for (std::size_t i = 0; i < to.lambda.size(); ++i) to.lambda[i] += f * from.lambda[i];
        }
      }
      out.objective += rt * std::pow(L_joint, variant.temper);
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

void compare(const Dataset& data, const JointController& jc, int chunks, const Variant& variant = {}) {
  const LearningData d = prepare(data);
  std::vector<ControllerShape> shapes;
  for (const auto& c : jc.agents) shapes.push_back(c.shape);
  const double log_clip = variant.clip >= 0 ? std::log(static_cast<double>(variant.clip)) : ionides_log_weight_clip(d);
  const std::vector<double> log_rt =
      variant.weights == RewardWeights::paper ? std::vector<double>{} : reward_log_weights(d, variant.weights, log_clip);
  EStep e_step(d, shapes, chunks, 1, log_rt);
  REQUIRE(e_step.chunk_count() == std::min<std::size_t>(static_cast<std::size_t>(chunks), data.episodes.size()));
  engine::ThreadPool pool(2);
  const ExpectedCounts& r = e_step.run(jc, pool, static_cast<double>(variant.temper));
  const Brute b = brute_force(data, jc, variant);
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

// Datasets and controller sizes small enough to enumerate every node path.
struct BruteForceCase {
  SyntheticSpec spec;
  std::vector<int> nodes;
  std::size_t episodes;
};

std::vector<BruteForceCase> brute_force_cases() {
  return {
      {{2, 3, 2, 3, 2, 0.5, 0.9, 1}, {2, 3}, 4},
      {{3, 2, 3, 3, 2, 0.3, 0.95, 2}, {2, 1, 3}, 3},
      {{2, 2, 2, 4, 3, 0.7, 0.8, 3}, {3, 2}, 3},
  };
}

}  // namespace

TEST_CASE("E-step objective and counts equal brute-force enumeration", "[e_step]") {
  std::vector<BruteForceCase> cases = brute_force_cases();
  cases.push_back({{3, 3, 2, 2, 1, 0.5, 1.0, 4}, {3, 3, 3}, 5});  // duration 1 only: fully synchronous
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

namespace {

// Two episodes in which agent 0 decides twice at t = 1, agent 1 decides first at t = 1, and
// rewards fall at t = 0 and at decision instants (the tie rule).
Dataset simultaneous_decisions_and_late_starter() {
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
  return data;
}

}  // namespace

TEST_CASE("the E-step handles simultaneous decisions of one agent and late starters", "[e_step]") {
  const Dataset data = simultaneous_decisions_and_late_starter();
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

TEST_CASE("tempered, clipped and unweighted E-steps equal brute-force enumeration", "[e_step][variants]") {
  const std::vector<BruteForceCase> cases = brute_force_cases();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Dataset data = synthetic_dataset(cases[i].spec, cases[i].episodes);
    const LearningData d = prepare(data);
    engine::RandomStream s(200 + i, {});
    const JointController jc = sample_joint_controller(d.shapes(cases[i].nodes), s);
    // A clip that binds: the median of the per-epoch weights.
    std::vector<LD> w = inverse_behaviour(data);
    std::sort(w.begin(), w.end());
    const LD median = w[w.size() / 2];
    REQUIRE(w.back() > median);
    const std::vector<std::pair<const char*, Variant>> variants{
        {"P = 0.5", {0.5L, RewardWeights::paper, -1}},
        {"P = 0.2", {0.2L, RewardWeights::paper, -1}},
        {"clipped at the median", {1, RewardWeights::clipped, median}},
        {"clipped by the Ionides rule", {1, RewardWeights::clipped, -1}},
        {"clipped at the median, P = 0.6", {0.6L, RewardWeights::clipped, median}},
        {"no weights", {1, RewardWeights::none, -1}},
        {"no weights, P = 0.3", {0.3L, RewardWeights::none, -1}},
    };
    for (const auto& [name, variant] : variants) {
      DYNAMIC_SECTION("case " << i << ", " << name) {
        compare(data, jc, 1, variant);
        compare(data, jc, 3, variant);
      }
    }
  }
}

TEST_CASE("a tempered E-step handles simultaneous decisions of one agent and late starters", "[e_step][variants]") {
  const Dataset data = simultaneous_decisions_and_late_starter();
  engine::RandomStream s(7, {});
  const JointController jc = sample_joint_controller(prepare(data).shapes(std::vector<int>{3}), s);
  compare(data, jc, 2, {0.4L, RewardWeights::paper, -1});
  compare(data, jc, 2, {0.7L, RewardWeights::clipped, 10});
  compare(data, jc, 2, {1, RewardWeights::none, -1});
}

TEST_CASE("reward weights: paper and unclipped equal LearningData::log_rt bit for bit; the Ionides clip", "[e_step][variants]") {
  const Dataset data = synthetic_dataset({3, 4, 3, 8, 3, 0.4, 0.9, 8}, 25);
  const LearningData d = prepare(data);
  CHECK(reward_log_weights(d, RewardWeights::paper, 0.0) == d.log_rt);
  CHECK(reward_log_weights(d, RewardWeights::clipped, std::numeric_limits<double>::infinity()) == d.log_rt);
  // The Ionides rule against a direct long double computation.
  const LD c = ionides_clip(data);
  CHECK(std::abs(static_cast<LD>(ionides_log_weight_clip(d)) - std::log(c)) <= 1e-12L * std::abs(std::log(c)));
  // Clipped and unweighted values, epoch by epoch.
  const double log_c = ionides_log_weight_clip(d);
  const std::vector<double> clipped = reward_log_weights(d, RewardWeights::clipped, log_c);
  const std::vector<double> none = reward_log_weights(d, RewardWeights::none, log_c);
  std::size_t binding = 0;
  for (std::size_t e = 0; e < d.total_epochs(); ++e) {
    if (d.log_rt[e] == -std::numeric_limits<double>::infinity()) {
      CHECK(clipped[e] == d.log_rt[e]);
      CHECK(none[e] == d.log_rt[e]);
      continue;
    }
    const double base = d.log_discount[e] + std::log(d.reward[e] - d.r_min);
    CHECK(none[e] == Approx(base).epsilon(1e-14));
    CHECK(clipped[e] == Approx(base + std::min(-d.log_behaviour_epoch[e], log_c)).epsilon(1e-14));
    if (-d.log_behaviour_epoch[e] > log_c) ++binding;
  }
  CHECK(binding > 0);  // the rule binds on this data
  // Names.
  for (RewardWeights w : {RewardWeights::paper, RewardWeights::clipped, RewardWeights::none})
    CHECK(parse_reward_weights(reward_weights_name(w)) == w);
  CHECK_THROWS_WITH(parse_reward_weights("clip"), Catch::Contains("unknown PoEM weights 'clip'") &&
                                                      Catch::Contains("paper, clipped or none"));
  // An override of the wrong size, and a bad P.
  CHECK_THROWS_WITH(EStep(d, d.shapes(std::vector<int>{2}), 1, 1, std::vector<double>(3)),
                    Catch::Contains("3 reward weights"));
  EStep e_step(d, d.shapes(std::vector<int>{2}), 1, 1);
  engine::RandomStream s(3, {});
  const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{2}), s);
  engine::ThreadPool pool(1);
  CHECK_THROWS_WITH(e_step.run(jc, pool, 0.0), Catch::Contains("temper must be in (0, 1]"));
  CHECK_THROWS_WITH(e_step.run(jc, pool, 1.5), Catch::Contains("temper must be in (0, 1]"));
}

TEST_CASE("the MAP M-step normalizes the counts to K sub-episodes and adds alpha on valid entries", "[e_step][variants]") {
  const SyntheticSpec spec{2, 5, 3, 5, 2, 0.5, 0.9, 12};
  Dataset data = synthetic_dataset(spec, 30);
  for (auto& e : data.episodes)
    for (auto& dec : e.decisions) dec.observation = std::min(dec.observation, 3);  // observation 4 never seen
  const LearningData d = prepare(data);
  const int Q = 2, M = 3, O = 5;
  engine::RandomStream s(9, {});
  const JointController start = sample_joint_controller(d.shapes(std::vector<int>{Q}), s);
  EStep e_step(d, d.shapes(std::vector<int>{Q}), 3, 1);
  engine::ThreadPool pool(1);
  const ExpectedCounts& counts = e_step.run(start, pool);
  const double f = static_cast<double>(d.episodes) * std::exp(counts.log_scale - counts.log_objective);
  // Every agent decides at t = 0, so every sub-episode reaches mu: its normalized counts sum to K.
  for (const auto& a : counts.agents) CHECK(f * a.mu.sum() == Approx(static_cast<double>(d.episodes)).epsilon(1e-12));

  // Masks: the entries chosen in the data are valid, plus entry 0 everywhere; the rest invalid.
  std::vector<std::vector<std::uint8_t>> valid(2, std::vector<std::uint8_t>(O * M, 0)), first(2, std::vector<std::uint8_t>(M, 0));
  for (int n = 0; n < 2; ++n) {
    for (int o = 0; o < O; ++o) valid[static_cast<std::size_t>(n)][static_cast<std::size_t>(o * M)] = 1;
    first[static_cast<std::size_t>(n)][0] = 1;
  }
  for (std::size_t k = 0; k < d.episodes; ++k)
    for (int n = 0; n < 2; ++n) {
      const std::size_t b = d.decision_begin[k * 2 + static_cast<std::size_t>(n)], end = d.decision_begin[k * 2 + static_cast<std::size_t>(n) + 1];
      for (std::size_t i = b; i < end; ++i) {
        if (i == b) first[static_cast<std::size_t>(n)][static_cast<std::size_t>(d.action[i])] = 1;
        valid[static_cast<std::size_t>(n)][static_cast<std::size_t>(d.observation[i] * M + d.action[i])] = 1;
      }
    }
  const double alpha = 1.5;
  for (bool masked : {false, true}) {
    DYNAMIC_SECTION((masked ? "masked" : "all entries valid")) {
      const MapPrior prior{alpha, masked ? &valid : nullptr, masked ? &first : nullptr};
      JointController jc = start;
      m_step(counts, d, jc, prior);
      for (std::size_t n = 0; n < 2; ++n) {
        const Controller& c = jc.agents[n];
        const AgentCounts& a = counts.agents[n];
        auto ok = [&](const std::uint8_t* mask, int m) { return mask == nullptr || mask[m] != 0; };
        // mu and lambda0.
        for (int q = 0; q < Q; ++q) CHECK(c.mu(q) == Approx((f * a.mu(q) + alpha) / (f * a.mu.sum() + Q * alpha)).epsilon(1e-12));
        const std::uint8_t* fm = masked ? first[n].data() : nullptr;
        for (int q = 0; q < Q; ++q) {
          double z = 0.0;
          for (int m = 0; m < M; ++m) z += f * a.lambda0(q, m) + (ok(fm, m) ? alpha : 0.0);
          for (int m = 0; m < M; ++m)
            CHECK(c.lambda0(q, m) == Approx((f * a.lambda0(q, m) + (ok(fm, m) ? alpha : 0.0)) / z).epsilon(1e-12));
        }
        // delta and lambda, seen and unseen observations.
        for (int o = 0; o < O; ++o) {
          const auto& seen = d.seen_observations[n];
          const auto it = std::find(seen.begin(), seen.end(), o);
          const int slot = it == seen.end() ? -1 : static_cast<int>(it - seen.begin());
          const std::uint8_t* lm = masked ? valid[n].data() + o * M : nullptr;
          const auto count_d = [&](int q, int q2) { return slot < 0 ? 0.0 : f * a.delta_block(slot)(q, q2); };
          const auto count_l = [&](int q, int m) { return slot < 0 ? 0.0 : f * a.lambda_block(slot)(q, m); };
          for (int q = 0; q < Q; ++q) {
            double zd = 0.0, zl = 0.0;
            for (int q2 = 0; q2 < Q; ++q2) zd += count_d(q, q2) + alpha;
            for (int m = 0; m < M; ++m) zl += count_l(q, m) + (ok(lm, m) ? alpha : 0.0);
            for (int q2 = 0; q2 < Q; ++q2)
              CHECK(c.delta_at(q, o, q2) == Approx((count_d(q, q2) + alpha) / zd).epsilon(1e-12));
            for (int m = 0; m < M; ++m) {
              const double want = (count_l(q, m) + (ok(lm, m) ? alpha : 0.0)) / zl;
              CHECK(c.lambda_at(q, o, m) == Approx(want).epsilon(1e-12));
              if (!ok(lm, m)) CHECK(c.lambda_at(q, o, m) == 0.0);  // invalid entries stay out
            }
          }
        }
      }
      CHECK_NOTHROW(validate(jc));
      CHECK(std::isfinite(map_log_prior(jc, prior)));
    }
  }
  // Bad priors and masks.
  JointController jc = start;
  CHECK_THROWS_WITH(m_step(counts, d, jc, MapPrior{-1.0}), Catch::Contains("alpha must be finite and >= 0"));
  std::vector<std::vector<std::uint8_t>> short_mask(2, std::vector<std::uint8_t>(O * M - 1, 1));
  CHECK_THROWS_WITH(m_step(counts, d, jc, MapPrior{1.0, &short_mask}),
                    Catch::Contains("agent 0") && Catch::Contains("observations x actions"));
  std::vector<std::vector<std::uint8_t>> one_agent(1, std::vector<std::uint8_t>(M, 1));
  CHECK_THROWS_WITH(m_step(counts, d, jc, MapPrior{1.0, nullptr, &one_agent}), Catch::Contains("1 agents"));
}

// Every bit of the counts, in storage order (FNV-1a over the doubles' bytes).
static std::uint64_t counts_fingerprint(const ExpectedCounts& c, std::uint64_t h) {
  auto add = [&](const double* p, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto bits = std::bit_cast<std::uint64_t>(p[i]);
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xff;
        h *= 0x100000001b3ULL;
      }
    }
  };
  add(&c.log_objective, 1);
  add(&c.log_scale, 1);
  for (const auto& a : c.agents) {
    add(a.mu.data(), a.mu.size());
    add(a.lambda0.data(), a.lambda0.size());
    add(a.delta.data(), a.delta.size());
    add(a.lambda.data(), a.lambda.size());
  }
  return h;
}

TEST_CASE("the E-step kernels give the counts of the scalar loops they replaced, bit for bit", "[e_step]") {
  // The fingerprints were computed by the E-step before it was written on Eigen::Map kernels
  // (plain scalar loops). |Q| = 2, 5, 10 run kernels with the size fixed at compile time, 13 the
  // dynamic ones; P = 1 and P = 0.5. A change of summation order changes these.
  const std::pair<int, std::uint64_t> expected[] = {
      {2, 0x6ab7320945d85a37ULL}, {5, 0x8cb39dddb8aa6019ULL}, {10, 0x98485388953a8b3fULL}, {13, 0x65ff130cdf1d5acfULL}};
  const LearningData d = prepare(synthetic_dataset({3, 20, 5, 12, 3, 0.5, 0.95, 77}, 150));
  for (const auto& [Q, fingerprint] : expected) {
    engine::RandomStream s(11, {static_cast<std::uint64_t>(Q)});
    const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{Q}), s);
    EStep e(d, d.shapes(std::vector<int>{Q}), 2, 16);
    engine::ThreadPool pool(1);
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (double P : {1.0, 0.5}) h = counts_fingerprint(e.run(jc, pool, P), h);
    CAPTURE(Q);
    CHECK(h == fingerprint);
  }
}

TEST_CASE("the forward kernels with |Q| fixed at compile time equal the dynamic ones bit for bit", "[e_step]") {
  const LearningData d = prepare(synthetic_dataset({2, 6, 4, 20, 3, 0.5, 0.95, 5}, 20));
  for (int Q : {1, 3, 7, 10, 16}) {
    engine::RandomStream s(4, {static_cast<std::uint64_t>(Q)});
    const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{Q}), s);
    const detail::AgentDecisions dec = detail::decisions_of(d, 0, 0);  // agent 0 of episode 0
    const std::size_t J = dec.size();
    RowMatrix a1 = RowMatrix::Zero(static_cast<Eigen::Index>(J), Q), a2 = a1;
    std::vector<double> s1(J), l1(J), s2(J), l2(J);
    const std::size_t alive = detail::with_nodes(Q, [&](auto qn) {
      return detail::forward_n<decltype(qn)::value>(jc.agents[0], dec, a1, s1, l1);
    });
    CHECK(alive == detail::forward_n<Eigen::Dynamic>(jc.agents[0], dec, a2, s2, l2));
    CAPTURE(Q);
    CHECK(std::memcmp(a1.data(), a2.data(), alive * static_cast<std::size_t>(Q) * sizeof(double)) == 0);
    CHECK(std::memcmp(l1.data(), l2.data(), J * sizeof(double)) == 0);
  }
}

namespace {

// Two episodes whose weights differ by about 1e-600: in `heavy` agent a's first two choices have
// behaviour probability 1e-300 each, so every term after its second decision carries 1 / B =
// 1e600; `light` has ordinary probabilities. Observation 2 occurs only in `light`, observation 1
// in both. No double holds the light episode's counts at the heavy one's scale.
Dataset weights_1e600_apart(bool heavy_first) {
  Dataset data;
  data.header.gamma = 0.9;
  data.header.agents = {{"a", 3, 2}, {"b", 3, 2}};
  engine::EpisodeLog heavy;
  heavy.decisions = {{0.0, 0, 0, 0, 1e-300}, {0.0, 1, 0, 1, 0.5}, {1.0, 0, 1, 1, 1e-300},
                     {1.5, 1, 1, 0, 0.5},    {2.0, 0, 1, 0, 0.5}};
  heavy.rewards = {{0.5, 1.0}, {1.5, 2.0}, {2.5, 1.0}, {3.0, 0.5}};
  engine::EpisodeLog light;
  light.decisions = {{0.0, 0, 0, 1, 0.5}, {0.0, 1, 0, 0, 0.5}, {1.0, 0, 2, 0, 0.5},
                     {2.0, 0, 2, 1, 0.4}, {2.0, 1, 2, 1, 0.5}, {3.0, 0, 1, 1, 0.5}, {3.5, 0, 2, 0, 0.3}};
  light.rewards = {{0.5, 0.2}, {1.2, 3.0}, {2.2, 1.0}, {3.2, 2.0}, {4.0, 1.5}};
  data.episodes = heavy_first ? std::vector<engine::EpisodeLog>{heavy, light} : std::vector<engine::EpisodeLog>{light, heavy};
  return data;
}

// Each row of `got` (true counts = stored * 2^exponent * exp(log_scale)) against the brute-force
// row `want` (long double): the row's total to 1e-12 relative, and every entry of the normalized
// row to 1e-12.
void check_row(const double* got, int exponent, double log_scale, const LD* want, std::size_t size, const char* what) {
  LD gs = 0, ws = 0;
  for (std::size_t i = 0; i < size; ++i) {
    gs += static_cast<LD>(got[i]);
    ws += want[i];
  }
  INFO(what << ": brute-force row total " << static_cast<double>(std::log10(ws)) << " (log10)");
  if (ws == 0) {
    CHECK(gs == 0);
    return;
  }
  const LD total = gs * std::ldexp(LD(1), exponent) * std::exp(static_cast<LD>(log_scale));
  CHECK(std::abs(total / ws - 1) < 1e-12L);
  for (std::size_t i = 0; i < size; ++i) CHECK(std::abs(static_cast<LD>(got[i]) / gs - want[i] / ws) < 1e-12L);
}

}  // namespace

TEST_CASE("rows whose weight is 1e-600 of the largest are normalized exactly (block scales)", "[e_step]") {
  for (bool heavy_first : {true, false})
    for (int chunks : {1, 2}) {
      CAPTURE(heavy_first, chunks);
      const Dataset data = weights_1e600_apart(heavy_first);
      const LearningData d = prepare(data);
      engine::RandomStream s(5, {});
      const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{2, 3}), s);
      std::vector<ControllerShape> shapes;
      for (const auto& c : jc.agents) shapes.push_back(c.shape);
      EStep e_step(d, shapes, chunks, 1);
      engine::ThreadPool pool(2);
      const ExpectedCounts& r = e_step.run(jc, pool);
      const Brute b = brute_force(data, jc);
      check_close(std::exp(r.log_objective - r.log_scale),
                  b.objective / std::exp(static_cast<LD>(r.log_scale)), 1, "objective");
      bool tiny_row = false;
      for (std::size_t n = 0; n < jc.agents.size(); ++n) {
        const Controller& c = jc.agents[n];
        const auto Q = static_cast<std::size_t>(c.nodes()), O = static_cast<std::size_t>(c.observations()),
                   M = static_cast<std::size_t>(c.actions());
        const AgentCounts& rc = r.agents[n];
        const BruteCounts& bc = b.counts[n];
        check_row(rc.mu.data(), rc.first_exponent, r.log_scale, bc.mu.data(), Q, "mu");
        for (std::size_t q = 0; q < Q; ++q)
          check_row(rc.lambda0.row(static_cast<Eigen::Index>(q)).data(), rc.first_exponent, r.log_scale,
                    bc.lambda0.data() + q * M, M, "lambda0");
        for (std::size_t si = 0; si < d.seen_observations[n].size(); ++si) {
          const auto o = static_cast<std::size_t>(d.seen_observations[n][si]);
          const int ex = rc.block_exponent[si];
          for (std::size_t q = 0; q < Q; ++q) {
            std::vector<LD> want_d(Q), want_l(M);
            for (std::size_t q2 = 0; q2 < Q; ++q2) want_d[q2] = bc.delta[(q * O + o) * Q + q2];
            for (std::size_t m = 0; m < M; ++m) want_l[m] = bc.lambda[(q * O + o) * M + m];
            const LD wsum = std::accumulate(want_d.begin(), want_d.end(), LD(0));
            if (wsum > 0 && wsum / b.objective < 1e-500L) tiny_row = true;
            const auto s_ = static_cast<int>(si);
            const auto q_ = static_cast<Eigen::Index>(q);
            check_row(rc.delta_block(s_).row(q_).data(), ex, r.log_scale, want_d.data(), Q, "delta");
            check_row(rc.lambda_block(s_).row(q_).data(), ex, r.log_scale, want_l.data(), M, "lambda");
          }
        }
      }
      CHECK(tiny_row);  // the case is the one it claims to be
      // And the M-step's rows, against the brute-force rows normalized in long double.
      JointController next = jc;
      m_step(r, d, next);
      const auto& seen = d.seen_observations[0];
      const auto obs2 = static_cast<std::size_t>(std::find(seen.begin(), seen.end(), 2) - seen.begin());
      REQUIRE(obs2 < seen.size());
      for (int q = 0; q < 2; ++q) {
        const LD w0 = b.counts[0].delta[(static_cast<std::size_t>(q) * 3 + 2) * 2],
                 w1 = b.counts[0].delta[(static_cast<std::size_t>(q) * 3 + 2) * 2 + 1];
        CHECK(std::abs(static_cast<LD>(next.agents[0].delta_at(q, 2, 0)) - w0 / (w0 + w1)) < 1e-12L);
      }
    }
}
