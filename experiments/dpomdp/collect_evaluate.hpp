#pragma once
// Collection and evaluation on standard Dec-POMDPs (docs/dpomdp.md), wiring them to the
// learners: controllers as simulator policies, the behaviour policies and data collection, exact
// evaluation of a joint Mealy controller on the model, and on-policy Monte Carlo.
//
// A controller for a model with |O_n| observations of agent n has |O_n| + 1 observations: the
// last one is "start", what agent n sees at its first decision (which uses lambda0 anyway).
#include <cstdint>
#include <memory>
#include <string>

#include "engine/thread_pool.hpp"
#include "experiments/statistics.hpp"
#include "learning/controller.hpp"
#include "learning/controller_executor.hpp"
#include "learning/dataset.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/dpomdp/dpomdp_simulator.hpp"

namespace experiments::dpomdp {

using models::dpomdp::Model;

// Throws std::invalid_argument unless the controller has one valid agent per agent of the
// model with |O_n| + 1 observations and |A_n| actions.
void check_controller_fits(const Model& model, const learning::JointController& controller);

// The dataset's agent list: type = agent name, |O_n| + 1 observations, |A_n| actions.
std::vector<learning::AgentSpec> agent_specs(const Model& model);

// One agent's controller run decentralized (learning::ControllerExecutor, no mask); the
// probability it reports is p(m | h) with the nodes marginalized. With epsilon > 0 each action
// is, with probability epsilon, a uniform one drawn from `explore` (the executor's mixing).
class ControllerAgent final : public models::dpomdp::AgentPolicy {
 public:
  explicit ControllerAgent(const learning::Controller& controller) : executor_(controller) {}
  ControllerAgent(const learning::Controller& controller, double epsilon, engine::RandomStream explore)
      : executor_(controller, epsilon), explore_(explore) {}
  void reset(engine::RandomStream& stream) override { executor_.reset(stream, &explore_); }
  Choice act(int observation, bool first) override;

 private:
  learning::ControllerExecutor executor_;
  engine::RandomStream explore_;
};

// The epsilon-mixture "with probability mix the controller's choice, else uniform" as a controller
// of its own: lambda0' = mix lambda0 + (1 - mix) / |A|, lambda' likewise, mu and delta unchanged.
// Running it with ControllerExecutor gives exactly the mixture's p(m | h) (nodes marginalized).
learning::JointController mixed_controller(const learning::JointController& controller, double mix);

struct CollectOptions {
  int horizon = 10;       // steps per episode, >= 1
  double discount = 1.0;  // dataset gamma, in (0, 1]
  // "random", "mixed" (mixed_controller with `mix`) or "controller" (the controller run by
  // ControllerAgent with `epsilon`; the header names the controller's fingerprint and epsilon).
  std::string policy = "random";
  std::shared_ptr<const learning::JointController> controller;  // for "mixed" and "controller"
  double mix = 0.0;                                             // for "mixed", in [0, 1]
  double epsilon = 0.0;                                         // for "controller", in [0, 1]
  std::size_t episodes = 1;
  std::uint64_t seed = 1;
  std::size_t first_episode = 0;  // episode k draws from streams (seed, k, ...)
};

// Episode k's world draws from (seed, {k, 0}), agent n's policy from (seed, {k, 1, n}) and, for
// "controller" with epsilon > 0, its exploration from (seed, {k, 2, n}).
// The result does not depend on the pool size.
learning::Dataset collect_dataset(const Model& model, const CollectOptions& options, engine::ThreadPool& pool);

struct ExactValue {
  double value = 0.0;
  int horizon = 0;  // 0 = infinite
  double discount = 1.0;
  std::size_t system_size = 0;  // |S| x |Q_joint| x |JO|
  bool sparse = false;          // solved with SparseLU (else dense LU); finite horizons: false
};

// The exact expected value sum_{t < horizon} discount^t R(s_t, a_t) of the joint controller
// (horizon 0: infinite, needs discount < 1). Linear system over x = (s, joint node, joint
// observation), the point just before the joint action is drawn: dense LU up to `dense_limit`
// unknowns, SparseLU beyond. Finite horizons by backward induction.
ExactValue exact_value(const Model& model, const learning::JointController& controller, double discount, int horizon,
                       std::size_t dense_limit = 2000);

// Mean and standard error of the discounted return over `episodes` on-policy episodes of
// `horizon` steps (episode k: world (seed, {k, 0}), agent n (seed, {k, 1, n})).
Statistic on_policy_value(const Model& model, const learning::JointController& controller, double discount,
                          int horizon, std::size_t episodes, std::uint64_t seed, engine::ThreadPool& pool);

// The number of steps after which an infinite-horizon return is truncated in Monte Carlo:
// the smallest H with discount^H max|R| / (1 - discount) <= 1e-9 (at most 100000).
int truncation_horizon(const Model& model, double discount);

}  // namespace experiments::dpomdp
