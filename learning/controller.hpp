#pragma once
// Mealy finite-state controllers (docs/learning.md, "The controller"): one per agent, Theta_n =
// (mu, lambda0, delta, lambda) with |Q_n| nodes, |O_n| observations and |M_n| macro-actions.
//   mu(q)              initial node distribution
//   lambda0(q, m)      first macro-action given the first node
//   delta(q, o, q')    node transition on the new observation o
//   lambda(q', o, m)   macro-action from the new node q' and the same observation o
// Plain data on Eigen storage. delta and lambda are stored observation-major so that the
// |Q| x |Q| (resp. |Q| x |M|) block of one observation is contiguous: row o * |Q| + q.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/random_stream.hpp"

namespace learning {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The sizes of one agent's controller.
struct ControllerShape {
  int nodes = 1;
  int observations = 1;
  int actions = 1;
  friend bool operator==(const ControllerShape&, const ControllerShape&) = default;
};

// Rows block * nodes .. block * nodes + nodes - 1 of an observation-major matrix (a view): the
// one place the block offset is written, for Controller and AgentCounts (e_step.hpp).
template <class Matrix>
auto observation_rows(Matrix& m, int block, int nodes) {
  return m.middleRows(static_cast<Eigen::Index>(block) * nodes, nodes);
}

struct Controller {
  ControllerShape shape;
  Eigen::VectorXd mu;  // nodes
  RowMatrix lambda0;   // nodes x actions
  RowMatrix delta;     // (observations * nodes) x nodes, row o * nodes + q
  RowMatrix lambda;    // (observations * nodes) x actions, row o * nodes + q'

  Controller() = default;
  // Every row uniform. Throws std::invalid_argument unless all sizes are >= 1.
  explicit Controller(ControllerShape shape);

  int nodes() const { return shape.nodes; }
  int observations() const { return shape.observations; }
  int actions() const { return shape.actions; }

  // The block of observation o: delta(., o, .) is |Q| x |Q| (row q, column q'), lambda(., o, .)
  // is |Q| x |M| (row q', column m). Views into the storage (contiguous, row-major).
  auto delta_block(int o) { return observation_rows(delta, o, shape.nodes); }
  auto delta_block(int o) const { return observation_rows(delta, o, shape.nodes); }
  auto lambda_block(int o) { return observation_rows(lambda, o, shape.nodes); }
  auto lambda_block(int o) const { return observation_rows(lambda, o, shape.nodes); }

  double delta_at(int q, int o, int q_next) const { return delta_block(o)(q, q_next); }
  double& delta_at(int q, int o, int q_next) { return delta_block(o)(q, q_next); }
  double lambda_at(int q, int o, int m) const { return lambda_block(o)(q, m); }
  double& lambda_at(int q, int o, int m) { return lambda_block(o)(q, m); }
};

// The controllers of all agents, plus labels carried along from the data they were learned on.
struct JointController {
  std::vector<Controller> agents;
  std::string scenario_hash;             // "" when unknown
  std::vector<std::string> agent_types;  // empty, or one label per agent
};

// Checks sizes, finiteness, entries in [0, 1] and that every row sums to 1 within 1e-6.
// Throws std::invalid_argument naming the first offending row.
void validate(const Controller& controller);
void validate(const JointController& controller);

// Every row drawn from Dirichlet(1), in the order mu, lambda0 rows, delta rows, lambda rows
// (storage order), so a stream reproduces the controller.
Controller sample_controller(ControllerShape shape, engine::RandomStream& stream);
JointController sample_joint_controller(std::span<const ControllerShape> shapes, engine::RandomStream& stream);

}  // namespace learning
