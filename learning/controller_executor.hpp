#pragma once
// Runs one agent's controller as a policy (docs/learning.md, "The controller", and "Initiation sets"): reset(stream) draws q0 ~ mu;
// act(o, valid, first) draws the node (first decision: q0; later: q ~ delta(q_prev, o, .)) and
// then the macro-action from lambda0(q0, .) or lambda(q, o, .), with the macro-actions outside
// `valid` masked and the rest renormalized (uniform over the valid set if no mass is left).
// Decentralized: an executor sees only its own agent's observations.
//
// Epsilon mixing (docs/learning.md, "Collecting with a controller"): with epsilon E > 0 the
// executor draws the node and the controller's macro-action exactly as with E = 0 (from the
// stream given to reset), and then, from a second stream of its own, replaces the macro-action
// with probability E by one drawn uniformly from the valid set. The probability it reports is
// the mixture's with the nodes summed out: with the belief b_j over the node q_j given the
// agent's history (b_0 = mu), l_j(q) = (1 - E) lambda~(q, o_j, m_j) + E / |valid(o_j)|
// (lambda~ the masked row, lambda0~ at decision 0), p_j = sum_q b_j(q) l_j(q), and
// b_{j+1}(q') proportional to sum_q b_j(q) l_j(q) delta(q, o_{j+1}, q'). E = 0 runs exactly
// the arithmetic and the draws of an executor without mixing.
#include <memory>
#include <span>
#include <vector>

#include "engine/random_stream.hpp"
#include "learning/controller.hpp"

namespace learning {

class ControllerExecutor {
 public:
  struct Choice {
    int action = 0;
    // p(m_j | h_j): the probability that this controller, with this mask, chooses `action` given
    // the agent's history of observations and macro-actions (nodes marginalized). This is the
    // behaviour probability to record when the executor generates data.
    double probability = 1.0;
    // p(m_j | q_j, o_j): the masked probability given the sampled node.
    double node_probability = 1.0;
  };

  // The controller and the stream passed to reset() must outlive the executor's use.
  // epsilon in [0, 1] (std::invalid_argument otherwise).
  explicit ControllerExecutor(const Controller& controller, double epsilon = 0.0);

  // Starts an episode: draws q0 ~ mu from `stream`, which later act() calls also draw from.
  // With epsilon > 0, `explore` (the exploration coin and the uniform macro-action) is required
  // and must outlive the episode; with epsilon = 0 it is not used.
  void reset(engine::RandomStream& stream, engine::RandomStream* explore = nullptr);

  // `valid` has one entry per macro-action (true = in the initiation set of `observation`);
  // empty means all valid. Throws std::invalid_argument if no macro-action is valid, or the
  // observation or mask size is out of range, or reset() was not called.
  Choice act(int observation, std::span<const bool> valid, bool first);
  Choice act(int observation, const std::vector<bool>& valid, bool first);

  int node() const { return node_; }
  double epsilon() const { return epsilon_; }
  const Controller& controller() const { return *controller_; }

 private:
  // Masked, renormalized copy of `row` into `out` (uniform over the valid set if no mass is left).
  void masked(const double* row, std::span<const bool> valid, std::vector<double>& out) const;

  const Controller* controller_;
  engine::RandomStream* stream_ = nullptr;
  engine::RandomStream* explore_ = nullptr;
  double epsilon_ = 0.0;
  int node_ = 0;
  std::vector<double> belief_;      // p(q_{j-1} | h_{j-1}), for probability
  std::vector<double> predicted_;   // p(q_j | h_{j-1}, o_j)
  std::vector<double> weights_;
  std::vector<double> scratch_;
  std::unique_ptr<bool[]> mask_copy_;  // for the std::vector<bool> overload
};

}  // namespace learning
