// awr and mcem on the SAR simulator (docs/learning.md, "awr", "mcem").
#include <limits>

#include <catch2/catch.hpp>

#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/awr.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/learning_data.hpp"
#include "learning/mcem.hpp"
#include "learning/valid_sets.hpp"
#include "models/scenario.hpp"
#include "tests/controller_bits.hpp"

using namespace experiments;

namespace {

const std::string kScenario = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";

using test_support::same_bits;

learning::LearningData collected(std::size_t K, double rho, std::uint64_t seed) {
  engine::ThreadPool pool(2);
  CollectionRequest r;
  r.scenario_path = kScenario;
  r.rho = rho;
  r.seed = seed;
  r.episodes = K;
  return learning::prepare(collect_dataset(r, pool));
}

}  // namespace

TEST_CASE("awr with beta = +inf and greedy is exactly the frequency baseline on collected SAR data", "[awr][collect]") {
  for (double rho : {0.5, 0.85}) {
    const auto data = collected(60, rho, 12);
    learning::AwrSettings s;
    s.beta = std::numeric_limits<double>::infinity();
    CHECK(same_bits(learning::awr_controller(data, s), learning::frequency_controller(data, data.valid)));
    // A finite beta weighs the choices: on this data some row differs from the counts' argmax.
    s.beta = 0.25;
    CHECK_FALSE(same_bits(learning::awr_controller(data, s), learning::frequency_controller(data, data.valid)));
  }
}

TEST_CASE("mcem on SAR: the same result with 1 and 2 threads, every episode counted", "[mcem][collect]") {
  const auto train = collected(30, 0.85, 3);
  const SarEpisodeSource source(models::load_scenario(kScenario), scenario_hash(kScenario));
  learning::McemSettings s;
  s.nodes = 2;
  s.iterations = 2;
  s.episodes_per_iteration = 12;
  s.validation_episodes = 10;
  const auto init = learning::frequency_controller(train, train.valid);
  const auto restrictions = learning::action_restrictions(train);
  engine::ThreadPool one(1), two(2);
  const auto a = learning::run_mcem(init, restrictions, source, s, 77, one);
  const auto b = learning::run_mcem(init, restrictions, source, s, 77, two);
  CHECK(same_bits(a.controller, b.controller));
  REQUIRE(a.iterations.size() == 2u);
  std::size_t expected = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &x = a.iterations[i], &y = b.iterations[i];
    CHECK(x.current_value == y.current_value);
    CHECK(x.candidate_value == y.candidate_value);
    CHECK(x.objective_ess == y.objective_ess);
    CHECK(x.log_objective == y.log_objective);
    CHECK(x.accepted == y.accepted);
    expected += 12 + 10 + 10;  // collection, theta_i's and theta''s validation
    CHECK(x.simulated_episodes == expected);
    CHECK(x.objective_ess >= 1.0 - 1e-9);
    CHECK(x.objective_ess <= 12.0 + 1e-9);
    CHECK(x.log_objective.size() == 4u);  // em_steps = 3 updates
  }
  CHECK(a.simulated_episodes == expected);
  // The start is in the initiation sets: its projection is itself (up to the rounding of the
  // renormalization), and every node starts from the frequency baseline's rows.
  const auto projected = learning::executed_controller(a.start, train);
  for (std::size_t n = 0; n < a.start.agents.size(); ++n) {
    CHECK((projected.agents[n].lambda - a.start.agents[n].lambda).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((projected.agents[n].lambda0 - a.start.agents[n].lambda0).cwiseAbs().maxCoeff() < 1e-12);
  }
}
