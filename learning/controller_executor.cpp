#include <algorithm>
#include "learning/controller_executor.hpp"

#include <stdexcept>
#include <string>

namespace learning {

ControllerExecutor::ControllerExecutor(const Controller& controller, double epsilon)
    : controller_(&controller),
      epsilon_(epsilon),
      belief_(static_cast<std::size_t>(controller.nodes())),
      predicted_(static_cast<std::size_t>(controller.nodes())),
      weights_(static_cast<std::size_t>(controller.actions())),
      scratch_(static_cast<std::size_t>(controller.actions())),
      mask_copy_(new bool[static_cast<std::size_t>(controller.actions())]) {
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw std::invalid_argument("ControllerExecutor: epsilon " + std::to_string(epsilon) + " outside [0, 1]");
}

void ControllerExecutor::reset(engine::RandomStream& stream, engine::RandomStream* explore) {
  if (epsilon_ > 0.0 && explore == nullptr)
    throw std::invalid_argument("ControllerExecutor::reset: epsilon > 0 needs an exploration stream");
  stream_ = &stream;
  explore_ = explore;
  const Controller& c = *controller_;
  node_ = stream.categorical(std::span<const double>(c.mu.data(), static_cast<std::size_t>(c.nodes())));
  for (int q = 0; q < c.nodes(); ++q) belief_[static_cast<std::size_t>(q)] = c.mu(q);
}

void ControllerExecutor::masked(const double* row, std::span<const bool> valid, std::vector<double>& out) const {
  const int M = controller_->actions();
  double total = 0.0;
  int count = 0;
  for (int m = 0; m < M; ++m) {
    const bool ok = valid.empty() || valid[static_cast<std::size_t>(m)];
    out[static_cast<std::size_t>(m)] = ok ? row[m] : 0.0;
    total += out[static_cast<std::size_t>(m)];
    count += ok ? 1 : 0;
  }
  if (total > 0.0) {
    for (int m = 0; m < M; ++m) out[static_cast<std::size_t>(m)] /= total;
  } else {
    for (int m = 0; m < M; ++m) {
      const bool ok = valid.empty() || valid[static_cast<std::size_t>(m)];
      out[static_cast<std::size_t>(m)] = ok ? 1.0 / count : 0.0;
    }
  }
}

ControllerExecutor::Choice ControllerExecutor::act(int observation, const std::vector<bool>& valid, bool first) {
  if (valid.size() > static_cast<std::size_t>(controller_->actions()))
    throw std::invalid_argument("ControllerExecutor::act: mask has " + std::to_string(valid.size()) +
                                " entries for " + std::to_string(controller_->actions()) + " macro-actions");
  for (std::size_t m = 0; m < valid.size(); ++m) mask_copy_[m] = valid[m];
  return act(observation, std::span<const bool>(mask_copy_.get(), valid.size()), first);
}

ControllerExecutor::Choice ControllerExecutor::act(int observation, std::span<const bool> valid, bool first) {
  const Controller& c = *controller_;
  const int Q = c.nodes(), M = c.actions();
  if (stream_ == nullptr) throw std::invalid_argument("ControllerExecutor::act: reset() was not called");
  if (observation < 0 || observation >= c.observations())
    throw std::invalid_argument("ControllerExecutor::act: observation " + std::to_string(observation) +
                                " outside [0, " + std::to_string(c.observations()) + ")");
  if (!valid.empty() && valid.size() != static_cast<std::size_t>(M))
    throw std::invalid_argument("ControllerExecutor::act: mask has " + std::to_string(valid.size()) +
                                " entries for " + std::to_string(M) + " macro-actions");
  bool any = valid.empty();
  for (bool v : valid) any = any || v;
  if (!any) throw std::invalid_argument("ControllerExecutor::act: no valid macro-action");

  // Node draw and the predictive node distribution p(q_j | h_{j-1}, o_j).
  if (first) {
    for (int q = 0; q < Q; ++q) predicted_[static_cast<std::size_t>(q)] = c.mu(q);
  } else {
    const auto D = c.delta_block(observation);
    node_ = stream_->categorical(std::span<const double>(D.row(node_).data(), static_cast<std::size_t>(Q)));
    for (int q2 = 0; q2 < Q; ++q2) predicted_[static_cast<std::size_t>(q2)] = 0.0;
    for (int q = 0; q < Q; ++q)
      for (int q2 = 0; q2 < Q; ++q2) predicted_[static_cast<std::size_t>(q2)] += belief_[static_cast<std::size_t>(q)] * D(q, q2);
  }
  auto row_of = [&](int q) {
    return first ? c.lambda0.row(q).data() : c.lambda_block(observation).row(q).data();
  };
  masked(row_of(node_), valid, weights_);
  Choice choice;
  choice.action = stream_->categorical(std::span<const double>(weights_.data(), weights_.size()));
  choice.node_probability = weights_[static_cast<std::size_t>(choice.action)];
  // Epsilon mixing: the controller's draws above are those of E = 0; the coin and the uniform
  // macro-action come from the exploration stream.
  double uniform = 0.0;  // E / |valid(o_j)|
  if (epsilon_ > 0.0) {
    int count = 0;
    for (int m = 0; m < M; ++m) count += valid.empty() || valid[static_cast<std::size_t>(m)] ? 1 : 0;
    uniform = epsilon_ / count;
    if (explore_->uniform01() < epsilon_) {
      int k = explore_->uniform_int(0, count - 1);
      for (int m = 0; m < M; ++m)
        if ((valid.empty() || valid[static_cast<std::size_t>(m)]) && k-- == 0) {
          choice.action = m;
          break;
        }
    }
    choice.node_probability = (1.0 - epsilon_) * weights_[static_cast<std::size_t>(choice.action)] + uniform;
  }

  // Marginal over nodes, and the belief update for the next decision: l_j(q) is the masked row's
  // probability, mixed with the uniform choice when E > 0.
  double total = 0.0, controller_total = 0.0;
  for (int q = 0; q < Q; ++q) {
    masked(row_of(q), valid, scratch_);
    const double lambda = scratch_[static_cast<std::size_t>(choice.action)];
    const double l = epsilon_ > 0.0 ? (1.0 - epsilon_) * lambda + uniform : lambda;
    const double b = predicted_[static_cast<std::size_t>(q)] * l;
    belief_[static_cast<std::size_t>(q)] = b;
    total += b;
    controller_total += predicted_[static_cast<std::size_t>(q)] * lambda;
  }
  // p_j = sum_q b_j(q) l_j(q) = (1 - E) sum_q b_j(q) lambda~(q) + E / |valid| (the belief sums to
  // 1), written so that E = 1 records exactly the random policy's 1 / |valid|. A sum of products
  // that is 1 in exact arithmetic can round to just above 1.
  choice.probability = std::min(epsilon_ > 0.0 ? (1.0 - epsilon_) * controller_total + uniform : total, 1.0);
  if (total > 0.0) {
    for (int q = 0; q < Q; ++q) belief_[static_cast<std::size_t>(q)] /= total;
  } else {  // cannot happen with a valid controller; keep the executor usable
    for (int q = 0; q < Q; ++q) belief_[static_cast<std::size_t>(q)] = q == node_ ? 1.0 : 0.0;
    choice.probability = choice.node_probability;
  }
  return choice;
}

}  // namespace learning
