// mcem on standard Dec-POMDPs (docs/learning.md, "mcem"), where a controller's value is exact.
#include <cmath>
#include <iostream>
#include <set>

#include <catch2/catch.hpp>

#include "engine/thread_pool.hpp"
#include "experiments/dpomdp/dpomdp_episode_source.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/learning_data.hpp"
#include "learning/mcem.hpp"
#include "learning/row_search.hpp"
#include "learning/valid_sets.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "tests/dpomdp/dpomdp_test_paths.hpp"
#include "tests/controller_bits.hpp"

using namespace experiments::dpomdp;
using dpomdp_test::kProblems;

namespace {

using test_support::same_bits;

// The frequency baseline of K uniform-random episodes: a deterministic reactive controller.
learning::JointController frequency_init(const Model& model, int horizon, std::size_t K, engine::ThreadPool& pool) {
  CollectOptions o;
  o.horizon = horizon;
  o.episodes = K;
  o.seed = 5;
  return learning::frequency_controller(learning::prepare(collect_dataset(model, o, pool)));
}

// The reference horizons of docs/dpomdp.md, undiscounted: Dec-Tiger H = 4 (4.802755) and the
// broadcast channel H = 5 (4.79), the optima of masplan.org's table.
struct ReferenceCase {
  const char* file;
  int horizon;
  double optimum;
};
constexpr ReferenceCase kReferenceCases[] = {{"dectiger.dpomdp", 4, 4.802755}, {"broadcast.dpomdp", 5, 4.79}};

}  // namespace

TEST_CASE("mcem from a deterministic start with eta = 0 and E = 0 never changes", "[mcem][dpomdp]") {
  engine::ThreadPool pool(2);
  const auto model = models::dpomdp::load_dpomdp(kProblems + "dectiger.dpomdp");
  const DpomdpEpisodeSource source(model, 4, 1.0);
  const auto init = frequency_init(model, 4, 200, pool);
  for (int Q : {1, 3}) {
    learning::McemSettings s;
    s.nodes = Q;
    s.iterations = 4;
    s.episodes_per_iteration = 60;
    s.validation_episodes = 40;
    s.epsilon = 0.0;
    s.noise = 0.0;
    const auto r = learning::run_mcem(init, {}, source, s, 9, pool);
    CAPTURE(Q);
    // Every node copies the init's rows exactly.
    for (std::size_t n = 0; n < init.agents.size(); ++n)
      for (int q = 0; q < Q; ++q) {
        CHECK(r.start.agents[n].lambda0.row(q) == init.agents[n].lambda0.row(0));
        for (int o = 0; o < init.agents[n].observations(); ++o)
          CHECK(r.start.agents[n].lambda_block(o).row(q) == init.agents[n].lambda_block(o).row(0));
      }
    CHECK(same_bits(r.controller, r.start));
    CHECK(r.accepted == 0);
    for (const auto& it : r.iterations) {
      CHECK_FALSE(it.accepted);
      CHECK(it.candidate_value == it.current_value);  // EM cannot move a deterministic row
    }
  }
}

TEST_CASE("mcem: every iteration's EM steps do not decrease their objective; thread-count invariant", "[mcem][dpomdp]") {
  const auto model = models::dpomdp::load_dpomdp(kProblems + "dectiger.dpomdp");
  const DpomdpEpisodeSource source(model, 4, 1.0);
  engine::ThreadPool one(1), two(2);
  const auto init = frequency_init(model, 4, 200, two);
  learning::McemSettings s;
  s.nodes = 2;
  s.iterations = 5;
  s.episodes_per_iteration = 100;
  s.validation_episodes = 100;
  s.em_steps = 4;
  const auto a = learning::run_mcem(init, {}, source, s, 21, one);
  const auto b = learning::run_mcem(init, {}, source, s, 21, two);
  CHECK(same_bits(a.controller, b.controller));
  CHECK(same_bits(a.start, b.start));
  REQUIRE(a.iterations.size() == 5u);
  for (std::size_t i = 0; i < a.iterations.size(); ++i) {
    const auto &x = a.iterations[i], &y = b.iterations[i];
    CAPTURE(i);
    CHECK(x.log_objective == y.log_objective);
    CHECK(x.current_value == y.current_value);
    CHECK(x.candidate_value == y.candidate_value);
    CHECK(x.objective_ess == y.objective_ess);
    CHECK(x.accepted == y.accepted);
    CHECK(x.accepted == (x.candidate_value > x.current_value));
    REQUIRE(x.log_objective.size() == 5u);  // exactly em_steps updates
    for (std::size_t t = 1; t < x.log_objective.size(); ++t)
      CHECK(x.log_objective[t] >= x.log_objective[t - 1] - 1e-12 * std::abs(x.log_objective[t - 1]));
    CHECK(x.objective_ess > 0.0);
    CHECK(x.objective_ess <= 100.0 + 1e-9);
  }
  // N + V per iteration, and V more for a candidate that differs from theta_i.
  std::size_t total = 0;
  for (const auto& x : a.iterations) total = x.simulated_episodes;
  CHECK(a.simulated_episodes == total);
  CHECK(a.simulated_episodes >= 5u * 200u);
  CHECK(a.simulated_episodes <= 5u * 300u);
}

TEST_CASE("mcem's seeds: every iteration and purpose has its own", "[mcem]") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed : {1ULL, 2ULL}) {
    seen.insert(seed);
    for (int i = 0; i < 50; ++i) {
      const auto s = learning::mcem_seeds(seed, i);
      seen.insert(s.collection);
      seen.insert(s.validation);
    }
  }
  CHECK(seen.size() == 2u + 2u * 100u);
}

TEST_CASE("mcem on Dec-Tiger and broadcast never exceeds the known optimum", "[mcem][dpomdp]") {
  engine::ThreadPool pool(2);
  for (const ReferenceCase& c : kReferenceCases) {
    const auto model = models::dpomdp::load_dpomdp(kProblems + c.file);
    const DpomdpEpisodeSource source(model, c.horizon, 1.0);
    const auto init = frequency_init(model, c.horizon, 300, pool);
    learning::McemSettings s;
    s.nodes = 2;
    s.iterations = 8;
    s.episodes_per_iteration = 150;
    s.validation_episodes = 150;
    const auto r = learning::run_mcem(init, {}, source, s, 3, pool);
    const double start = exact_value(model, r.start, 1.0, c.horizon).value;
    const double learned = exact_value(model, r.controller, 1.0, c.horizon).value;
    std::cout << "mcem on " << c.file << " (H = " << c.horizon << ", |Q| = 2, T = 8, N = V = 150): exact value "
              << learned << " (start " << start << ", init " << exact_value(model, init, 1.0, c.horizon).value
              << "), optimum " << c.optimum << ", " << r.accepted << " accepted, " << r.simulated_episodes
              << " simulated episodes\n";
    CHECK(learned <= c.optimum + 1e-6);
    CHECK(start <= c.optimum + 1e-6);
  }
}

TEST_CASE("rowsearch on Dec-Tiger and broadcast: below the optimum, and the exact value of the start is kept or bettered",
          "[rowsearch][dpomdp]") {
  engine::ThreadPool pool(2);
  for (const ReferenceCase& c : kReferenceCases) {
    const auto model = models::dpomdp::load_dpomdp(kProblems + c.file);
    const DpomdpEpisodeSource source(model, c.horizon, 1.0);
    const auto init = frequency_init(model, c.horizon, 300, pool);
    learning::RowSearchSettings s;
    s.rounds = 4;
    s.screen_episodes = 200;
    s.validation_episodes = 2000;
    const auto r = learning::run_row_search(init, {}, source, s, 11, pool);
    const double start = exact_value(model, init, 1.0, c.horizon).value;
    const double learned = exact_value(model, r.controller, 1.0, c.horizon).value;
    std::cout << "rowsearch on " << c.file << " (H = " << c.horizon << ", |Q| = 1): exact value " << learned
              << " (start " << start << "), optimum " << c.optimum << ", " << r.rounds.size() << " rounds, "
              << r.simulated_episodes << " simulated episodes\n";
    CHECK(learned <= c.optimum + 1e-6);
    // Validation on 2000 common seeds: a change that loses in exact value would have to win there.
    CHECK(learned >= start - 1e-9);
  }
}
