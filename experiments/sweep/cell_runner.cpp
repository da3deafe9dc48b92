#include "experiments/sweep/cell_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/random_stream.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/estimators.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/isem.hpp"
#include "learning/learner.hpp"
#include "learning/memory_estimate.hpp"
#include "learning/off_policy.hpp"
#include "learning/reward_weights.hpp"
#include "learning/valid_sets.hpp"

namespace experiments {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

learning::JointController learn(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario,
                                const PreparedData& data, SharedRuns& shared, engine::ThreadPool& pool,
                                CellMetrics& m, bool& scored_eval, const std::string& scenario_hash) {
  const learning::Learner& learner = learner_of(key.algorithm);
  learning::LearnerRun run;
  run.train = &data.train;
  run.eval = &data.eval;
  run.nodes = {key.Q};
  run.slots = key.M;  // learning::poem_slots for PoEM cells (enumerate_cells)
  run.selection = selection_name(key.algorithm);
  run.seeds.learning = seed_for(config, key.repetition, SeedPurpose::learning);
  // Rollouts and a simulating learner's episodes draw from streams used for nothing else.
  run.seeds.rollouts = seed_for(config, key.repetition, SeedPurpose::rollouts);
  run.seeds.simulation = seed_for(config, key.repetition, SeedPurpose::simulation);
  run.restrict_to_initiation_sets = config.restrict_to_initiation_sets;
  const learning::LearnerSettings& settings = config.settings_of(learner, key.axes);
  run.rollout_return = [&scenario, &pool](const learning::JointController& c, std::uint64_t seed, std::size_t episodes) {
    return evaluate_on_policy(scenario, controller_policy_factory(std::make_shared<const learning::JointController>(c)),
                              seed, episodes, pool)
        .discounted_return.mean;
  };
  run.pool = &pool;
  // A learner that simulates runs the scenario.
  std::optional<SarEpisodeSource> simulator;
  if (learner.needs_simulator()) {
    simulator.emplace(scenario, scenario_hash);
    run.simulator = &*simulator;
  }
  // The run holds one controller (its per-iteration objectives are negligible beside it).
  const std::size_t run_bytes = learning::controller_bytes(data.train.shapes(std::vector<int>{key.Q}));
  // The first run depends on what PoEM reads: the cell's axes that apply to PoEM.
  const AxisValues first_run_axes = axes_for(algorithm_named("poem"), key.axes);
  run.share_run = [&shared, &key, &first_run_axes, run_bytes](int slot, int iteration,
                                                             const std::function<learning::PoemResult()>& go) {
    if (slot != 0 || iteration != 1) return go();
    return shared.first_run.get(FirstRunKey(key.rho, key.repetition, key.K, key.Q, first_run_axes), run_bytes, go);
  };
  learning::LearnerResult result = learner.learn(settings, run);
  m.poem_iterations = result.poem_iterations;
  m.poem_runs = result.poem_runs;
  m.isem_restarts = result.isem_restarts;
  m.isem_iterations = result.isem_iterations;
  m.best_eval_per_iteration = std::move(result.best_eval_per_iteration);
  m.simulated_episodes = result.simulated_episodes;
  scored_eval = result.eval_value.has_value();
  if (scored_eval) m.eval_value = *result.eval_value;
  m.curve = std::move(result.curve);
  return std::move(result.controller);
}

}  // namespace

std::optional<CellKey> same_record_as(const SweepConfig& config, const CellKey& key) {
  const Algorithm isem_eq1 = algorithm_named("isem"), poem_algorithm = algorithm_named("poem");
  if (key.algorithm != isem_eq1 || key.M != learning::poem_slots) return std::nullopt;
  if (std::find(config.algorithms.begin(), config.algorithms.end(), poem_algorithm) == config.algorithms.end())
    return std::nullopt;
  CellKey poem = key;
  poem.algorithm = poem_algorithm;
  poem.axes = axes_for(poem_algorithm, key.axes);  // iSEM's own axes do not change M = 1's run
  return poem;
}

CellRecord alias_record(const CellRecord& source, const CellKey& key) {
  CellRecord r = source;
  r.key = key;
  return r;
}

std::map<CellKey, CellRecord> with_simulated_episodes(const SweepConfig& config, const std::map<CellKey, CellRecord>& records) {
  std::map<CellKey, CellRecord> out = records;
  for (auto& [key, r] : out)
    if (std::string(selection_name(key.algorithm)) == "rollouts")
      r.metrics.simulated_episodes = static_cast<std::uint64_t>(r.metrics.poem_runs) *
                                     static_cast<std::uint64_t>(config.isem(key.axes).rollout_episodes);
  return out;
}

CellRecord run_cell(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario, DataCache& cache,
                    SharedRuns& shared, engine::ThreadPool& pool) {
  CellRecord record;
  record.key = key;
  auto& m = record.metrics;
  const auto data = cache.get(key.rho, key.repetition);
  m.collect_seconds = data->collect_seconds;  // shared by the cells of the repetition
  const EvaluationSettings& evaluation = config.evaluation_of(key.axes);

  const auto t_learn = Clock::now();
  const auto prepared = cache.prepared(key.rho, key.repetition, key.K, evaluation.eval_episodes(key.K));
  bool learner_scored_eval = false;
  const learning::JointController best = learn(config, key, scenario, *prepared, shared, pool, m, learner_scored_eval,
                                               cache.scenario_hash());
  m.learn_seconds = seconds_since(t_learn);

  const auto t_eval = Clock::now();
  // Off-policy on D_test, of the policy that is executed.
  const auto d_test = cache.test(key.rho, key.repetition, evaluation.test_episodes);
  const learning::JointController executed =
      config.restrict_to_initiation_sets ? learning::executed_controller(best, *d_test) : best;
  const auto test = learning::evaluate_off_policy(*d_test, executed);
  m.test_value = test.value;
  m.test_ess = test.effective_sample_size;
  std::vector<learning::Estimator> estimators;
  for (const auto& name : evaluation.estimators) estimators.push_back(learning::parse_estimator(name));
  for (const auto& e : learning::estimate(*d_test, executed, estimators))
    m.estimates[std::string(learning::estimator_name(e.estimator))] = {
        e.defined ? e.value : std::nan(""), e.log_abs_value, e.sign, e.effective_sample_size, e.largest_episode_share};
  // A learner that scores nothing on D_eval gets eq. 1 there, of the executed controller.
  if (!learner_scored_eval) m.eval_value = learning::evaluate_off_policy(prepared->eval, executed).value;

  // The learned controller is simulated (the executor applies the initiation sets itself).
  const auto controller = std::make_shared<const learning::JointController>(best);
  const std::uint64_t seed = seed_for(config, key.repetition, SeedPurpose::onpolicy);
  const auto episodes = static_cast<std::size_t>(evaluation.onpolicy_episodes);
  const auto on = shared.onpolicy.get(best, seed, episodes, [&] {
    return evaluate_on_policy(scenario, controller_policy_factory(controller), seed, episodes, pool);
  });
  m.onpolicy_value = on.discounted_return.mean;
  m.onpolicy_se = on.discounted_return.se;
  m.victims_saved = on.saved.mean;
  m.victims_lost = on.lost.mean;
  m.evaluate_seconds = seconds_since(t_eval);
  return record;
}

}  // namespace experiments
