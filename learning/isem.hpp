#pragma once
// iSEM, the paper's Algorithm 1 with the stopping rule of docs/learning.md. M slots; at iteration t
// (1-based) every slot in I draws a controller with every row ~ Dirichlet(1) from the stream
// isem_slot_stream(seed, i, t), runs PoEM on D_train and is scored v_i = V(D_eval; Theta_i).
// Theta* = argmax_i v_i (lowest index on ties); J = {i : v* - v_i < epsilon} (epsilon |v*| in
// relative mode); I = the others. The score is eq. 1 on D_eval unless IsemConfig::score says
// otherwise (docs/learning.md, "iSEM").
// Stops when I is empty or after T_max iterations. v* never decreases. Slots run concurrently on
// the pool; the result is identical whatever the pool size. PoEM is iSEM with M = 1 (poem_slots,
// defaults.hpp).
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/defaults.hpp"
#include "learning/estimators.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"
#include "learning/poem.hpp"

namespace learning {

// How the threshold epsilon is read: `absolute` in value units (the paper), `relative` as a
// fraction of |v*|.
enum class EpsilonMode { absolute, relative };
const char* epsilon_mode_name(EpsilonMode mode);
EpsilonMode parse_epsilon_mode(const std::string& name);  // throws std::invalid_argument

// Scores a slot's learned controller (higher is better). Called concurrently from the pool's
// threads with the slot (0-based) and iteration (1-based), so an implementation that draws random
// numbers must derive its streams from them to keep the result independent of the pool size.
using SlotScorer = std::function<OffPolicyValue(const JointController& controller, int slot, int iteration)>;

// Slot scores from a plain value (e.g. a simulated mean return) and from an estimate (an
// undefined one, such as WIS with every weight 0, ranks below every defined score).
OffPolicyValue selection_score(double value);
OffPolicyValue selection_score(const EstimatorValue& estimate);

struct IsemConfig {
  // Defaults: learning/defaults.hpp.
  int slots = defaults::isem_slots;  // M (poem_slots: PoEM)
  double epsilon = defaults::epsilon;  // in value units (EpsilonMode::absolute)
  EpsilonMode epsilon_mode = EpsilonMode::absolute;  // defaults::epsilon_mode
  int max_iterations = defaults::t_max;  // T_max
  std::uint64_t seed = defaults::seed;
  // Draw the initial controllers over the initiation sets of the training data and score the
  // executed (projected) controller (valid_sets.hpp). No effect on data without sets.
  bool restrict_to_initiation_sets = true;
  // Empty: the paper's eq. 1 on D_eval (of the executed controller when restricting).
  SlotScorer score;
  PoemConfig poem;
  // Wraps each slot's PoEM run: must return run()'s result, but may take it from an identical
  // earlier run. A sweep shares slot 0 of iteration 1 (PoEM's run: the same data, start and
  // settings) between its PoEM and iSEM cells. Empty: run() directly. Called concurrently.
  std::function<PoemResult(int slot, int iteration, const std::function<PoemResult()>& run)> share_run;
};

struct IsemSlotRun {
  int slot = 0;
  PoemResult poem;       // poem.controller is left empty here (the slot's controller is in IsemResult)
  OffPolicyValue value;  // V(D_eval; Theta_slot)
};

struct IsemIteration {
  int iteration = 0;                        // 1-based
  std::vector<IsemSlotRun> runs;            // the slots of I that were (re)sampled, by slot
  std::vector<OffPolicyValue> slot_values;  // every slot's value after the iteration
  int best_slot = 0;
  OffPolicyValue best_value;
};

struct IsemResult {
  JointController best;  // Theta*
  OffPolicyValue best_value;
  int best_slot = 0;
  std::vector<IsemIteration> iterations;
  bool converged = false;  // stopped because I was empty (not T_max)
};

void validate(const IsemConfig& config);

// The stream of slot `slot` (0-based) at iteration `iteration` (1-based).
engine::RandomStream isem_slot_stream(std::uint64_t seed, int slot, int iteration);

// `nodes`: |Q_n|, one value for all agents or one per agent. Throws std::invalid_argument on a
// bad config or mismatched data.
IsemResult run_isem(const LearningData& train, const LearningData& eval, std::span<const int> nodes,
                    const IsemConfig& config, engine::ThreadPool& pool);

}  // namespace learning
