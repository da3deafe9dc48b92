// The controller executor's epsilon mixing (docs/learning.md, "Collecting with a controller"):
// the probability it records is the behaviour's with the nodes summed out, checked against a
// brute-force sum over node paths and against the frequencies of many simulated histories.
#include <cmath>
#include <map>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"
#include "learning/controller.hpp"
#include "learning/controller_executor.hpp"

using namespace learning;

namespace {

// A fixed observation sequence and its masks: decision 0 at observation 0 with all 3
// macro-actions valid, decision 1 at observation 1 with {0, 2} valid, decision 2 at
// observation 2 with all valid.
const std::vector<int> kObs{0, 1, 2};
const std::vector<std::vector<bool>> kValid{{}, {true, false, true}, {}};

// The masked row, uniform over the valid set when no mass is left.
std::vector<double> masked(const double* row, const std::vector<bool>& valid, int M) {
  std::vector<double> out(static_cast<std::size_t>(M));
  double total = 0.0;
  int count = 0;
  for (int m = 0; m < M; ++m) {
    const bool ok = valid.empty() || valid[static_cast<std::size_t>(m)];
    out[static_cast<std::size_t>(m)] = ok ? row[m] : 0.0;
    total += out[static_cast<std::size_t>(m)];
    count += ok;
  }
  for (int m = 0; m < M; ++m) {
    const bool ok = valid.empty() || valid[static_cast<std::size_t>(m)];
    out[static_cast<std::size_t>(m)] = total > 0.0 ? out[static_cast<std::size_t>(m)] / total : (ok ? 1.0 / count : 0.0);
  }
  return out;
}

// P(m_0, m_1, m_2 | o_0, o_1, o_2) of the E-mixed behaviour, by summing over every node path
// q_0, q_1, q_2: mu(q0) l_0(q0) delta(q0, o1, q1) l_1(q1) delta(q1, o2, q2) l_2(q2).
double brute_force(const Controller& c, double E, const std::vector<int>& m) {
  const int Q = c.nodes(), M = c.actions();
  auto l = [&](int j, int q) {
    const double* row = j == 0 ? c.lambda0.row(q).data() : c.lambda_block(kObs[static_cast<std::size_t>(j)]).row(q).data();
    const auto& v = kValid[static_cast<std::size_t>(j)];
    int count = 0;
    for (int a = 0; a < M; ++a) count += v.empty() || v[static_cast<std::size_t>(a)];
    return (1.0 - E) * masked(row, v, M)[static_cast<std::size_t>(m[static_cast<std::size_t>(j)])] + E / count;
  };
  double total = 0.0;
  for (int q0 = 0; q0 < Q; ++q0)
    for (int q1 = 0; q1 < Q; ++q1)
      for (int q2 = 0; q2 < Q; ++q2)
        total += c.mu(q0) * l(0, q0) * c.delta_at(q0, kObs[1], q1) * l(1, q1) * c.delta_at(q1, kObs[2], q2) * l(2, q2);
  return total;
}

Controller random_controller(int Q, std::uint64_t seed) {
  engine::RandomStream s(seed, {1});
  return sample_controller({Q, 3, 3}, s);
}

}  // namespace

TEST_CASE("the executor's recorded probabilities multiply to the behaviour's probability of the history",
          "[executor][epsilon]") {
  for (int Q : {1, 3}) {
    for (double E : {0.0, 0.3, 1.0}) {
      const Controller c = random_controller(Q, 11 + static_cast<std::uint64_t>(Q));
      for (std::uint64_t episode = 0; episode < 50; ++episode) {
        engine::RandomStream stream(5, {episode}), explore(5, {episode, 1});
        ControllerExecutor x(c, E);
        x.reset(stream, &explore);
        double product = 1.0, node_product = 1.0;
        std::vector<int> m;
        for (std::size_t j = 0; j < 3; ++j) {
          const auto choice = x.act(kObs[j], kValid[j], j == 0);
          product *= choice.probability;
          node_product *= choice.node_probability;
          m.push_back(choice.action);
        }
        CAPTURE(Q, E, episode);
        CHECK(product == Approx(brute_force(c, E, m)).epsilon(1e-12));
        // With several nodes the sampled node's probability is another number: recording it
        // would be wrong (E < 1; at E = 1 every node gives the same).
        if (Q == 3 && E < 1.0) CHECK(std::abs(node_product - product) > 1e-9 * product);
      }
    }
  }
}

TEST_CASE("E = 0 draws exactly what an executor without mixing draws; E = 1 is the random policy",
          "[executor][epsilon]") {
  const Controller c = random_controller(3, 4);
  for (std::uint64_t episode = 0; episode < 30; ++episode) {
    engine::RandomStream a(9, {episode}), b(9, {episode}), explore(9, {episode, 1});
    ControllerExecutor plain(c), mixed(c, 0.0);
    plain.reset(a);
    mixed.reset(b, &explore);
    for (std::size_t j = 0; j < 3; ++j) {
      const auto x = plain.act(kObs[j], kValid[j], j == 0), y = mixed.act(kObs[j], kValid[j], j == 0);
      CHECK(x.action == y.action);
      CHECK(x.probability == y.probability);  // bit for bit
      CHECK(x.node_probability == y.node_probability);
    }
    engine::RandomStream s(9, {episode}), e(9, {episode, 1});
    ControllerExecutor random(c, 1.0);
    random.reset(s, &e);
    for (std::size_t j = 0; j < 3; ++j) {
      const auto x = random.act(kObs[j], kValid[j], j == 0);
      CHECK(x.probability == (j == 1 ? 0.5 : 1.0 / 3.0));
      if (j == 1) CHECK(x.action != 1);
    }
  }
  CHECK_THROWS_AS(ControllerExecutor(c, 1.5), std::invalid_argument);
  ControllerExecutor needs_stream(c, 0.2);
  engine::RandomStream s(1);
  CHECK_THROWS_AS(needs_stream.reset(s), std::invalid_argument);
}

TEST_CASE("the frequencies of simulated histories match the recorded probabilities (chi-square)",
          "[executor][epsilon]") {
  // 27 possible histories (m_0, m_1, m_2) of a stochastic |Q| = 2 controller at E = 0.25; the
  // expected count of each is n times the product of its recorded probabilities (the same for
  // every occurrence, and checked against the node-path sum above). Pearson's statistic over
  // the histories with positive probability is compared with the chi-square quantile at
  // 1 - 1e-4 (a fixed seed: the test is deterministic; a correct executor fails it with
  // probability 1e-4 over seeds, a wrong probability by a few percent fails it for sure).
  const Controller c = random_controller(2, 21);
  const double E = 0.25;
  const std::size_t n = 40000;
  std::map<std::vector<int>, std::size_t> counts;
  std::map<std::vector<int>, double> recorded;
  for (std::uint64_t episode = 0; episode < n; ++episode) {
    engine::RandomStream stream(77, {episode}), explore(77, {episode, 1});
    ControllerExecutor x(c, E);
    x.reset(stream, &explore);
    std::vector<int> m;
    double product = 1.0;
    for (std::size_t j = 0; j < 3; ++j) {
      const auto choice = x.act(kObs[j], kValid[j], j == 0);
      m.push_back(choice.action);
      product *= choice.probability;
    }
    ++counts[m];
    const auto [it, fresh] = recorded.emplace(m, product);
    if (!fresh) REQUIRE(it->second == Approx(product).epsilon(1e-12));
  }
  double chi2 = 0.0, total = 0.0;
  int cells = 0;
  for (int a = 0; a < 3; ++a)
    for (int b : {0, 2})
      for (int d = 0; d < 3; ++d) {
        const std::vector<int> m{a, b, d};
        const double p = brute_force(c, E, m);
        total += p;
        const double expected = p * static_cast<double>(n);
        const double observed = counts.count(m) ? static_cast<double>(counts[m]) : 0.0;
        if (counts.count(m)) CHECK(recorded[m] == Approx(p).epsilon(1e-12));
        chi2 += (observed - expected) * (observed - expected) / expected;
        ++cells;
      }
  CHECK(total == Approx(1.0).epsilon(1e-12));
  const double critical = boost::math::quantile(boost::math::chi_squared(cells - 1), 1.0 - 1e-4);
  INFO("chi-square " << chi2 << " on " << cells - 1 << " degrees of freedom, critical value " << critical);
  CHECK(chi2 < critical);
}
