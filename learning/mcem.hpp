#pragma once
// `mcem`: Monte-Carlo EM with the simulator (docs/learning.md, "mcem"; beyond the paper: Vlassis
// and Toussaint, ICML 2009; Wu, Zilberstein and Jennings, IJCAI 2013; PoWER, Kober and Peters
// 2011). Not batch: each iteration learns from fresh episodes of the current controller, drawn
// from an EpisodeSource, where PoEM's importance ratios L / B stay near 1.
//
// Start (mcem_start): every node copies the init's lambda0 and lambda rows (projected onto the
// valid sets), mixed as (1 - eta) row + eta Dirichlet(1) over the valid set; mu and delta rows
// are Dirichlet(1). Then for i = 0 .. T-1, from theta_0 = the start:
//   1. D_i = N episodes of theta_i, E-mixed (EpisodeSource::run, collection seed of i);
//   2. theta' = exactly em_steps PoEM updates (E-step, M-step; the paper's weights) from theta_i
//      on D_i only; the objective's ESS at theta' is logged;
//   3. theta_{i+1} = theta' if its mean return over V validation episodes (E = 0) beats theta_i's
//      on the same V seeds (common random numbers), else theta_i.
// Seeds: the start stream, and iteration i's collection and validation master seeds, are
// derived from one simulation_seed (mcem_seeds); the caller keeps that seed disjoint from every
// other use (final evaluation, D_test, iSEM's rollouts). Thread-count invariant.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/defaults.hpp"
#include "learning/episode_source.hpp"
#include "learning/learning_data.hpp"
#include "learning/valid_sets.hpp"

namespace learning {

struct McemSettings {
  int nodes = 1;                              // |Q| of every agent's controller
  int iterations = 30;                        // T
  std::size_t episodes_per_iteration = 200;   // N
  double epsilon = 0.1;                       // E of the collected episodes, in [0, 1]
  int em_steps = 3;                           // PoEM updates per iteration, >= 1
  std::size_t validation_episodes = 200;      // V, >= 1
  double noise = 0.05;                        // eta of the start, in [0, 1]
  int e_step_chunks = defaults::e_step_chunks;                          // as PoemConfig
  int e_step_min_chunk_episodes = defaults::e_step_min_chunk_episodes;  // as PoemConfig
};

// Throws std::invalid_argument naming the field.
void validate(const McemSettings& settings);

struct McemIteration {
  int iteration = 0;                    // i, 0-based
  std::size_t simulated_episodes = 0;   // episodes simulated so far, this iteration included
  double current_value = 0.0;           // theta_i's mean return over the V validation episodes
  double current_se = 0.0;
  double candidate_value = 0.0;         // theta''s, on the same seeds
  double candidate_se = 0.0;
  // Kish ESS (sum F_k)^2 / sum F_k^2 of the episodes' shares F_k = sum_e rt_{k,e} prod_n
  // L_n,k(j_n(e)) of the EM objective at theta' (paper weights), over the N episodes of D_i.
  double objective_ess = 0.0;
  // Kish ESS of the whole-trajectory weights W_k = prod_n L_n,k / B_n,k at theta' on D_i.
  double weight_ess = 0.0;
  std::vector<double> log_objective;    // log F of the em_steps + 1 E-steps (theta_i first, theta' last)
  bool accepted = false;
  // Wall time of the parts (not part of the result's identity: they vary between runs).
  double simulation_seconds = 0.0;      // collecting D_i
  double em_seconds = 0.0;              // preparing D_i, the EM steps and the ESS
  double validation_seconds = 0.0;      // the validation episodes of both controllers
};

struct McemResult {
  JointController start;       // theta_0
  JointController controller;  // theta_T
  std::vector<McemIteration> iterations;
  std::size_t simulated_episodes = 0;  // every episode simulated: collection and validation
  int accepted = 0;                    // iterations whose theta' was accepted
};

// The master seeds of iteration i (distinct purpose tags under simulation_seed): collection
// (seed, {i, 1}), validation (seed, {i, 2}); the start stream is (seed, {0, 0}).
struct McemSeeds {
  std::uint64_t collection = 0;
  std::uint64_t validation = 0;
};
McemSeeds mcem_seeds(std::uint64_t simulation_seed, int iteration);
engine::RandomStream mcem_start_stream(std::uint64_t simulation_seed);

// The start: init's rows (node q of init when it has `nodes` nodes, else its node 0, which it
// must then have alone) projected onto `restrictions` (one per agent, e.g.
// action_restrictions(D_train); empty: every entry valid), mixed with eta Dirichlet(1) over the
// valid set; mu and delta Dirichlet(1). The draws are those of sample_restricted_controller,
// in its order. Throws std::invalid_argument when init does not fit.
JointController mcem_start(const JointController& init, int nodes, double noise,
                           std::span<const ActionRestriction> restrictions, engine::RandomStream& stream);

// The whole run. `on_iteration` (optional) sees each iteration's log as it ends. The result
// does not depend on the pool size.
McemResult run_mcem(const JointController& init, std::span<const ActionRestriction> restrictions,
                    const EpisodeSource& source, const McemSettings& settings, std::uint64_t simulation_seed,
                    engine::ThreadPool& pool, const std::function<void(const McemIteration&)>& on_iteration = {});

// The EM objective's ESS as McemIteration::objective_ess defines it, on any data (paper weights).
double objective_ess(const LearningData& data, const JointController& controller);

}  // namespace learning
