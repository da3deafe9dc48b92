#pragma once
// The executed policy (docs/learning.md, "Initiation sets"). A MacDec-POMDP offers at each
// observation only the macro-actions of its initiation set; the executor
// (controller_executor.hpp) masks the others and renormalizes. So that learning and every
// estimator see the policy that runs:
// - restricted sampling: every Dirichlet(1) row is drawn over the valid entries only (lambda0
//   over the union of the sets of the decision-0 observations), the rest exactly 0. EM keeps
//   them 0 (an invalid macro-action never appears in the data, so it gets no count).
// - projection: a copy of a controller whose lambda rows are masked to the valid set of their
//   observation and renormalized (uniform over the valid set where no mass is left), lambda0
//   rows likewise over the decision-0 set, exactly as the executor runs it.
#include <span>
#include <vector>

#include "engine/random_stream.hpp"
#include "learning/controller.hpp"
#include "learning/learning_data.hpp"

namespace learning {

// Agent n's sets: lambda[o * |M| + m] and lambda0[m] (the decision-0 set).
struct ActionRestriction {
  ValidMask lambda;
  ValidMask lambda0;
};

// One per agent; empty when the data carries no initiation sets.
std::vector<ActionRestriction> action_restrictions(const LearningData& data);

// sample_controller with the rows restricted to the valid entries (`restriction` nullptr: all
// entries, identical to sample_controller). Storage order of the draws as in controller.hpp.
Controller sample_restricted_controller(ControllerShape shape, const ActionRestriction* restriction,
                                        engine::RandomStream& stream);
JointController sample_restricted_joint_controller(std::span<const ControllerShape> shapes,
                                                   std::span<const ActionRestriction> restrictions,
                                                   engine::RandomStream& stream);

// The controller the executor runs on this data's observations. Returns `controller` unchanged
// when the data carries no sets. Throws std::invalid_argument when an agent's decision-0
// observations do not all share one valid set (lambda0 has no observation to project by).
JointController executed_controller(const JointController& controller, const LearningData& data);

// A row with no data: uniform over the valid entries of `mask` (mask[m] != 0), or over every
// entry when mask is null or has none valid. The baselines' fallback (frequency, awr).
void set_uniform_over_valid(Eigen::Ref<Eigen::RowVectorXd> row, const std::uint8_t* mask);

}  // namespace learning
