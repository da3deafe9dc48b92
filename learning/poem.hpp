#pragma once
// PoEM (learning.md, "PoEM"): EM on sum_{k,e} rt_{k,e} prod_n L_n,k(j_n(e)) from a given start.
#include <vector>

#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/learning_data.hpp"

namespace learning {

struct PoemConfig {
  double tolerance = 1e-6;  // stop when the relative gain of the objective falls below this
  int max_iterations = 300;  // at most this many EM updates (M-steps)
  int e_step_chunks = 8;     // the E-step splits the episodes into min(e_step_chunks,
  int e_step_min_chunk_episodes = 64;  // max(1, K / e_step_min_chunk_episodes)) chunks (never depends on threads)
};

struct PoemResult {
  JointController controller;       // the last controller whose objective was computed
  // log of the shifted objective for the start and after each update (size iterations + 1).
  std::vector<double> log_objective;
  int iterations = 0;               // EM updates applied
  bool converged = false;           // stopped by the tolerance (or nothing to learn), not max_iterations
};

// Validates `config`; throws std::invalid_argument on bad values.
void validate(const PoemConfig& config);

// Throws std::invalid_argument when the controller does not fit the data.
PoemResult run_poem(const LearningData& train, JointController initial, const PoemConfig& config,
                    engine::ThreadPool& pool);
PoemResult run_poem(const LearningData& train, JointController initial, const PoemConfig& config = {});

}  // namespace learning
