#include "experiments/sweep/cell_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/random_stream.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/slot_scorers.hpp"
#include "learning/estimators.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/isem.hpp"
#include "learning/off_policy.hpp"
#include "learning/reward_weights.hpp"
#include "learning/valid_sets.hpp"

namespace experiments {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

learning::JointController learn(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario,
                                const PreparedData& data, SharedRuns& shared, engine::ThreadPool& pool,
                                CellMetrics& m) {
  if (key.algorithm == Algorithm::frequency) {
    m.poem_runs = 0;
    return learning::frequency_controller(data.train, data.train.valid);
  }
  learning::IsemConfig isem;
  isem.slots = key.M;  // learning::poem_slots for PoEM cells (enumerate_cells)
  isem.epsilon = config.isem.epsilon;
  isem.epsilon_mode = learning::parse_epsilon_mode(config.isem.epsilon_mode);
  isem.max_iterations = config.isem.t_max;
  isem.seed = seed_for(config, key.repetition, SeedPurpose::learning);
  isem.restrict_to_initiation_sets = config.restrict_to_initiation_sets;
  // Rollouts draw from (repetition, slot, iteration) streams used for nothing else.
  isem.score = slot_scorer(selection_name(key.algorithm), data.eval, config.restrict_to_initiation_sets, &scenario,
                           seed_for(config, key.repetition, SeedPurpose::rollouts),
                           static_cast<std::size_t>(config.isem.rollout_episodes), pool);
  isem.poem = poem_config(config.poem);
  // The run holds one controller (its per-iteration objectives are negligible beside it).
  const std::size_t run_bytes = controller_bytes(data.train.shapes(std::vector<int>{key.Q}));
  isem.share_run = [&shared, &key, run_bytes](int slot, int iteration,
                                              const std::function<learning::PoemResult()>& run) {
    if (slot != 0 || iteration != 1) return run();
    return shared.first_run.get(FirstRunKey(key.rho, key.repetition, key.K, key.Q), run_bytes, run);
  };
  const int nodes[] = {key.Q};
  const learning::IsemResult result = learning::run_isem(data.train, data.eval, nodes, isem, pool);
  for (const auto& it : result.iterations) {
    for (const auto& run : it.runs) {
      m.poem_iterations += run.poem.iterations;
      ++m.poem_runs;
    }
    m.best_eval_per_iteration.push_back(it.best_value.value);
  }
  m.isem_iterations = static_cast<int>(result.iterations.size());
  m.isem_restarts = m.poem_runs - isem.slots;
  m.eval_value = result.best_value.value;
  return result.best;
}

}  // namespace

learning::PoemConfig poem_config(const PoemSettings& settings) {
  learning::PoemConfig p;
  p.tolerance = settings.tolerance;
  p.max_iterations = settings.max_iterations;
  p.weights = learning::parse_reward_weights(settings.weights);
  p.weight_clip = settings.weight_clip;
  p.temper = settings.temper;
  p.temper_schedule = learning::parse_temper_schedule(settings.temper_schedule);
  p.temper_iterations = settings.temper_iterations;
  p.prior = settings.prior;
  learning::validate(p);
  return p;
}

FirstRunKey::FirstRunKey(double rho_, int repetition_, int K_, int Q_)
    : rho(rho_), repetition(repetition_), K(K_), Q(Q_) {
  std::uint64_t bits;
  std::memcpy(&bits, &rho, sizeof bits);
  digest = bits;
  for (const int v : {repetition, K, Q}) digest = digest * 0x100000001b3ULL ^ static_cast<std::uint64_t>(v);
}

std::optional<CellKey> same_record_as(const SweepConfig& config, const CellKey& key) {
  if (key.algorithm != Algorithm::isem || key.M != learning::poem_slots) return std::nullopt;
  if (std::find(config.algorithms.begin(), config.algorithms.end(), Algorithm::poem) == config.algorithms.end())
    return std::nullopt;
  CellKey poem = key;
  poem.algorithm = Algorithm::poem;
  return poem;
}

CellRecord alias_record(const CellRecord& source, const CellKey& key) {
  CellRecord r = source;
  r.key = key;
  return r;
}

CellRecord run_cell(const SweepConfig& config, const CellKey& key, const models::Scenario& scenario, DataCache& cache,
                    SharedRuns& shared, engine::ThreadPool& pool) {
  CellRecord record;
  record.key = key;
  auto& m = record.metrics;
  const auto data = cache.get(key.rho, key.repetition);
  m.collect_seconds = data->collect_seconds;  // shared by the cells of the repetition

  const auto t_learn = Clock::now();
  const auto prepared = cache.prepared(key.rho, key.repetition, key.K);
  const learning::JointController best = learn(config, key, scenario, *prepared, shared, pool, m);
  m.learn_seconds = seconds_since(t_learn);

  const auto t_eval = Clock::now();
  // Off-policy on D_test, of the policy that is executed.
  const learning::JointController executed =
      config.restrict_to_initiation_sets ? learning::executed_controller(best, data->test) : best;
  const auto test = learning::evaluate_off_policy(data->test, executed);
  m.test_value = test.value;
  m.test_ess = test.effective_sample_size;
  std::vector<learning::Estimator> estimators;
  for (const auto& name : config.evaluation.estimators) estimators.push_back(learning::parse_estimator(name));
  for (const auto& e : learning::estimate(data->test, executed, estimators))
    m.estimates[std::string(learning::estimator_name(e.estimator))] = {
        e.defined ? e.value : std::nan(""), e.log_abs_value, e.sign, e.effective_sample_size, e.largest_episode_share};
  if (key.algorithm == Algorithm::frequency) m.eval_value = learning::evaluate_off_policy(prepared->eval, executed).value;

  // The learned controller is simulated (the executor applies the initiation sets itself).
  const auto controller = std::make_shared<const learning::JointController>(best);
  const std::uint64_t seed = seed_for(config, key.repetition, SeedPurpose::onpolicy);
  const auto episodes = static_cast<std::size_t>(config.evaluation.onpolicy_episodes);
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
