// rowsearch (learning/row_search.hpp) on a synthetic environment whose value is known in closed
// form: two agents, each deciding at observations 0, 1, 2 in turn (observation 0 is its first
// decision, the lambda0 row); the team earns w[n][row][a] per decision plus noise whose size
// depends on the action, so common random numbers cancel part of it and not all.
#include <array>
#include <cmath>

#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "learning/row_search.hpp"
#include "tests/controller_bits.hpp"

namespace {

constexpr int kAgents = 2, kRows = 3, kActions = 3;
using Weights = std::array<std::array<std::array<double, kActions>, kRows>, kAgents>;

// Rows of agent 0 prefer actions 2, 0, 1; agent 1's 1, 2, 0; every other action loses 0.2-0.5.
constexpr Weights kWeights{{{{{0.0, -0.3, 0.4}, {0.5, 0.1, 0.0}, {-0.2, 0.3, 0.0}}},
                            {{{0.0, 0.5, 0.2}, {0.0, 0.1, 0.4}, {0.3, -0.1, 0.0}}}}};

class SyntheticSource final : public learning::EpisodeSource {
 public:
  learning::DatasetHeader header() const override {
    learning::DatasetHeader h;
    h.scenario_name = "synthetic";
    h.behaviour_policy = "controller";
    h.gamma = 1.0;
    for (int n = 0; n < kAgents; ++n) h.agents.emplace_back("agent", kRows, kActions);
    return h;
  }
  learning::Dataset run(const learning::JointController& c, double epsilon, std::uint64_t seed, std::size_t count,
                        engine::ThreadPool&) const override {
    (void)epsilon;  // rowsearch only runs E = 0
    learning::Dataset d;
    d.header = header();
    for (std::size_t k = 0; k < count; ++k) {
      engine::RandomStream choice(seed, {k, 0}), noise(seed, {k, 1});
      engine::EpisodeLog e;
      for (int j = 0; j < kRows; ++j)
        for (int n = 0; n < kAgents; ++n) {
          const auto& a = c.agents[static_cast<std::size_t>(n)];
          const auto row = j == 0 ? a.lambda0.row(0) : a.lambda.row(j);
          const std::array<double, kActions> w{row(0), row(1), row(2)};
          const int action = choice.categorical(w);
          e.decisions.push_back({static_cast<double>(j), n, j, action, w[static_cast<std::size_t>(action)]});
          // The same draw in every controller (common random numbers), scaled by the action.
          const double z = noise.normal(0.0, 1.0);
          e.rewards.push_back({static_cast<double>(j) + 0.5,
                               kWeights[static_cast<std::size_t>(n)][static_cast<std::size_t>(j)]
                                       [static_cast<std::size_t>(action)] + 0.3 * (1.0 + action) * z});
        }
      d.episodes.push_back(std::move(e));
    }
    return d;
  }
};

// Every row of every agent deterministic at action `a`.
learning::JointController all_at(int a) {
  learning::JointController c;
  for (int n = 0; n < kAgents; ++n) {
    learning::Controller x(learning::ControllerShape{1, kRows, kActions});
    x.mu(0) = 1.0;
    x.delta.setZero();
    x.delta.col(0).setOnes();
    x.lambda.setZero();
    x.lambda.col(a).setOnes();
    x.lambda0.setZero();
    x.lambda0(0, a) = 1.0;
    c.agents.push_back(x);
  }
  return c;
}

int choice(const learning::Controller& c, int row) {
  const auto r = row == 0 ? c.lambda0.row(0) : c.lambda.row(row);
  int best = 0;
  for (int m = 1; m < kActions; ++m)
    if (r(m) > r(best)) best = m;
  return best;
}

// The closed-form value of a deterministic controller: the noise has mean 0.
double exact(const learning::JointController& c) {
  double v = 0.0;
  for (int n = 0; n < kAgents; ++n)
    for (int j = 0; j < kRows; ++j)
      v += kWeights[static_cast<std::size_t>(n)][static_cast<std::size_t>(j)]
                   [static_cast<std::size_t>(choice(c.agents[static_cast<std::size_t>(n)], j))];
  return v;
}

using test_support::same_bits;

}  // namespace

TEST_CASE("rowsearch reaches the brute-force optimum of a separable problem", "[rowsearch]") {
  // Brute force over the 3^6 deterministic joint controllers: the optimum is unique.
  double best = -1e9;
  int best_code = -1, ties = 0;
  for (int code = 0; code < 729; ++code) {
    learning::JointController c = all_at(0);
    int x = code;
    for (int n = 0; n < kAgents; ++n)
      for (int j = 0; j < kRows; ++j, x /= 3) {
        auto& a = c.agents[static_cast<std::size_t>(n)];
        auto row = j == 0 ? a.lambda0.row(0) : a.lambda.row(j);
        row.setZero();
        row(x % 3) = 1.0;
      }
    const double v = exact(c);
    if (v > best + 1e-12) {
      best = v;
      best_code = code;
      ties = 0;
    } else if (std::abs(v - best) <= 1e-12) {
      ++ties;
    }
  }
  REQUIRE(ties == 0);
  REQUIRE(best == Approx(0.4 + 0.5 + 0.3 + 0.5 + 0.4 + 0.3));

  SyntheticSource source;
  engine::ThreadPool pool(2);
  learning::RowSearchSettings s;
  s.rounds = 6;
  s.screen_episodes = 200;
  s.validation_episodes = 400;
  const auto start = all_at(0);
  const auto r = learning::run_row_search(start, {}, source, s, 17, pool);
  CHECK(exact(r.controller) == Approx(best));
  // Row for row, the brute force's optimum (code: agent-major, row-minor, base 3).
  for (int n = 0, x = best_code; n < kAgents; ++n)
    for (int j = 0; j < kRows; ++j, x /= 3) CHECK(choice(r.controller.agents[static_cast<std::size_t>(n)], j) == x % 3);
  // Every round's accounting: N screening, N per candidate, V for the controller before the
  // changes and V per change tried.
  std::size_t episodes = 0;
  for (const auto& round : r.rounds) {
    CHECK(round.passed <= s.rows);
    CHECK(round.accepted.size() <= static_cast<std::size_t>(std::min(round.passed, s.max_changes)));
    episodes += s.screen_episodes * (1 + static_cast<std::size_t>(round.candidates)) +
                s.validation_episodes * (1 + static_cast<std::size_t>(std::min(round.passed, s.max_changes)));
    CHECK(round.simulated_episodes == episodes);
    CHECK(round.validation_after >= round.validation_before);
  }
  CHECK(r.simulated_episodes == episodes);
  // It stopped at a round that accepted nothing (the optimum has no improving row), before T.
  REQUIRE(!r.rounds.empty());
  CHECK(r.rounds.back().accepted.empty());
  CHECK(r.rounds.size() < static_cast<std::size_t>(s.rounds));
}

TEST_CASE("rowsearch: an unreachable threshold changes nothing; the optimum start stays; pool size is invisible",
          "[rowsearch]") {
  SyntheticSource source;
  engine::ThreadPool one(1), two(2);
  learning::RowSearchSettings s;
  s.screen_episodes = 50;
  s.validation_episodes = 60;
  s.min_t = 1e6;
  const auto start = all_at(1);
  const auto r = learning::run_row_search(start, {}, source, s, 3, one);
  CHECK(same_bits(r.controller, start));
  REQUIRE(r.rounds.size() == 1u);
  CHECK(r.rounds[0].passed == 0);
  CHECK(r.rounds[0].candidates == kAgents * kRows * (kActions - 1));  // 6 rows, 2 other choices each
  CHECK(r.simulated_episodes == 50u * (1 + 12) + 60u);

  s.min_t = 2.0;
  const auto a = learning::run_row_search(start, {}, source, s, 3, one);
  const auto b = learning::run_row_search(start, {}, source, s, 3, two);
  CHECK(same_bits(a.controller, b.controller));
  CHECK(a.simulated_episodes == b.simulated_episodes);

  // The optimum: every row at its best action. No change passes, or none survives validation.
  learning::JointController optimum = all_at(0);
  const int best[kAgents][kRows] = {{2, 0, 1}, {1, 2, 0}};
  for (int n = 0; n < kAgents; ++n)
    for (int j = 0; j < kRows; ++j) {
      auto& c = optimum.agents[static_cast<std::size_t>(n)];
      auto row = j == 0 ? c.lambda0.row(0) : c.lambda.row(j);
      row.setZero();
      row(best[n][j]) = 1.0;
    }
  const auto kept = learning::run_row_search(optimum, {}, source, s, 5, two);
  CHECK(same_bits(kept.controller, optimum));

  s.rows = 0;
  CHECK_THROWS_WITH(learning::run_row_search(start, {}, source, s, 3, one), Catch::Contains("rows"));
}
