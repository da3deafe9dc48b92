#pragma once
// A discrete Dec-POMDP as an episode generator behind the same episode record as the SAR
// simulator (engine::EpisodeLog; docs/dpomdp.md, "Simulator"):
// - every agent decides once per step, all synchronously: decision t of every agent is at time t;
// - the reward of step t (joint action a_t in state s_t) is recorded at time t + 1, so that the
//   epoch view (learning/DATASET_FORMAT.md, tie rule: a reward at the instant of a decision
//   belongs to the epoch before) gives it to the epoch of the decisions of step t. A dataset's
//   discounted return is then sum_t gamma^(t+1) r_t = gamma * (sum_t gamma^t r_t);
// - at step 0 no agent has observed anything: its observation is the extra index |O_n| ("start").
//   Agent n therefore has |O_n| + 1 observations in a dataset and in a controller.
#include <span>
#include <vector>

#include "engine/decision_log.hpp"
#include "engine/random_stream.hpp"
#include "models/dpomdp/dpomdp_model.hpp"

namespace models::dpomdp {

// One agent's decision rule: sees only its own observations.
class AgentPolicy {
 public:
  struct Choice {
    int action = 0;
    double probability = 1.0;  // p(action | the agent's history) under this policy
  };
  virtual ~AgentPolicy() = default;
  // Starts an episode; later act() calls may draw from `stream`, which outlives the episode.
  virtual void reset(engine::RandomStream& stream) = 0;
  // `observation` in [0, |O_n|], |O_n| at the first decision (`first`).
  virtual Choice act(int observation, bool first) = 0;
};

// Uniform over the agent's actions, probability 1 / |A_n|.
class UniformPolicy final : public AgentPolicy {
 public:
  explicit UniformPolicy(int actions);
  void reset(engine::RandomStream& stream) override { stream_ = &stream; }
  Choice act(int observation, bool first) override;

 private:
  int actions_;
  engine::RandomStream* stream_ = nullptr;
};

class Simulator {
 public:
  struct Step {
    double reward = 0.0;
    int next_state = 0;
    int joint_observation = 0;
  };
  explicit Simulator(const Model& model) : model_(&model) {}
  // s0 ~ b0.
  int reset(engine::RandomStream& stream);
  // s' ~ T(. | s, ja), jo ~ O(. | ja, s'); the reward is Model::step_reward(ja, s, s', jo).
  Step step(int ja, engine::RandomStream& stream);
  int state() const { return state_; }

 private:
  const Model* model_;
  int state_ = 0;
};

struct Episode {
  engine::EpisodeLog log;
  double discounted_return = 0.0;  // sum_{t < horizon} discount^t r_t
};

// Runs `horizon` >= 1 steps. The world (start state, transitions, observations) draws from
// `world`; each policy draws from its own stream given to its reset(). One policy per agent.
Episode run_episode(const Model& model, int horizon, double discount, std::span<AgentPolicy* const> policies,
                    engine::RandomStream& world, std::span<engine::RandomStream> agent_streams);

}  // namespace models::dpomdp
