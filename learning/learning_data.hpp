#pragma once
// A dataset prepared for learning and evaluation: everything that does not change between EM
// iterations, in flat contiguous arrays. Built once per dataset, read-only afterwards (shared by
// all iSEM slots and threads).
#include <cstddef>
#include <span>
#include <vector>

#include "engine/decision_log.hpp"
#include "learning/controller.hpp"
#include "learning/dataset.hpp"

namespace learning {

struct LearningData {
  int agents = 0;
  double gamma = 1.0;
  std::vector<int> observations;  // |O_n|
  std::vector<int> actions;       // |M_n|
  std::size_t episodes = 0;       // K

  // Decisions of agent n in episode k: [decision_begin[k * agents + n], decision_begin[k * agents + n + 1]).
  std::vector<std::size_t> decision_begin;
  std::vector<int> observation;         // o_j
  std::vector<int> action;              // m_j
  std::vector<int> observation_slot;    // index of o_j in seen_observations[n] (-1 for j = 0)
  std::vector<double> log_behaviour;    // log B_n(j) = sum_{i <= j} log p_i

  // Epochs of episode k: [epoch_begin[k], epoch_begin[k + 1]).
  std::vector<std::size_t> epoch_begin;
  std::vector<double> log_discount;         // tau_e * log(gamma)
  std::vector<double> reward;               // R_e
  std::vector<double> log_behaviour_epoch;  // sum_n log B_n(j_n(e))
  std::vector<double> log_rt;               // log rt_{k,e} with this data's r_min; -inf when rt = 0
  std::vector<int> last;                    // (all epochs) x agents: j_n(e), -1 before n's first decision

  double r_min = 0.0;  // the smallest R_e over all episodes and epochs
  // Per agent, the sorted observations seen at decisions j >= 1 (the only ones delta and lambda
  // are used with); expected counts are kept for these rows only.
  std::vector<std::vector<int>> seen_observations;
  // The initiation sets (dataset format 2), per agent: valid[n][o * |M_n| + m] != 0 when m may
  // be chosen at observation o; empty when the dataset carries no sets. initial_valid[n] (|M_n|
  // entries): the union of the sets of agent n's decision-0 observations in this data;
  // initial_valid_common[n]: every episode's decision 0 has that same set.
  std::vector<ValidMask> valid;
  std::vector<ValidMask> initial_valid;
  std::vector<char> initial_valid_common;
  bool has_valid_sets() const { return !valid.empty(); }
  std::size_t max_episode_decisions = 0;  // max over k of sum_n J_{k,n}
  std::size_t max_agent_decisions = 0;    // max over k, n of J_{k,n}

  // ---- Raw rewards, undiscounted (docs/estimators.md, "wpdis in continuous time" needs each reward's own time). ----
  // Rewards of episode k, in time order: [raw_reward_begin[k], raw_reward_begin[k + 1]).
  // raw_reward_epoch is the global index (into the epoch arrays above) of the epoch the reward
  // belongs to: the last epoch with tau_e < t (epoch 0 for t = 0), the epoch whose R_e holds it.
  std::vector<std::size_t> raw_reward_begin;
  std::vector<double> raw_reward_time;
  std::vector<double> raw_reward_value;
  std::vector<std::size_t> raw_reward_epoch;
  std::vector<double> epoch_time;  // tau_e of every epoch (log_discount holds only tau_e log gamma)
  // ---- end of raw rewards ----

  std::size_t decisions_of(std::size_t k, int n) const {
    const std::size_t i = k * static_cast<std::size_t>(agents) + static_cast<std::size_t>(n);
    return decision_begin[i + 1] - decision_begin[i];
  }
  std::size_t total_decisions() const { return observation.size(); }
  std::size_t total_epochs() const { return log_discount.size(); }
  std::vector<ControllerShape> shapes(std::span<const int> nodes) const;
};

// Episodes must be valid for `agents` (validate_episode); throws std::invalid_argument otherwise.
LearningData prepare(std::span<const engine::EpisodeLog> episodes, std::span<const AgentSpec> agents, double gamma);
LearningData prepare(const Dataset& dataset);

// Throws std::invalid_argument with a clear message unless the controller has one agent per
// agent of the data with matching observation and macro-action counts.
void check_compatible(const LearningData& data, const JointController& controller);

}  // namespace learning
