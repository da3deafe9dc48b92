#include "learning/m_step.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace learning {

namespace {

template <class RowIn, class RowOut>
void normalize_row(const RowIn& in, RowOut&& out) {
  const double s = in.sum();
  if (s > 0.0 && std::isfinite(s)) out = in / s;
}

void check_mask(const std::vector<std::vector<std::uint8_t>>* mask, const JointController& controller, bool first,
                const char* what) {
  if (mask == nullptr) return;
  if (mask->size() != controller.agents.size())
    throw std::invalid_argument(std::string("m_step: ") + what + " has " + std::to_string(mask->size()) +
                                " agents, the controller " + std::to_string(controller.agents.size()));
  for (std::size_t n = 0; n < controller.agents.size(); ++n) {
    const Controller& c = controller.agents[n];
    const auto want = static_cast<std::size_t>(first ? c.actions() : c.observations() * c.actions());
    if ((*mask)[n].size() != want)
      throw std::invalid_argument(std::string("m_step: agent ") + std::to_string(n) + ": " + what + " has " +
                                  std::to_string((*mask)[n].size()) + " entries, expected " + std::to_string(want) +
                                  (first ? " (actions)" : " (observations x actions)"));
  }
}

void check_prior(const MapPrior& prior, const JointController& controller) {
  if (!(prior.alpha >= 0.0) || !std::isfinite(prior.alpha))
    throw std::invalid_argument("m_step: the prior alpha must be finite and >= 0, got " + std::to_string(prior.alpha));
  check_mask(prior.valid, controller, false, "the valid-action mask");
  check_mask(prior.valid_first, controller, true, "the decision-0 valid-action mask");
}

// out = normalized (f * counts + alpha * mask) over one row; keeps `out` when the sum is 0.
template <class RowIn, class RowOut>
void map_row(const RowIn* in, double f, double alpha, const std::uint8_t* mask, RowOut&& out, Eigen::VectorXd& tmp) {
  const auto size = out.size();
  tmp.resize(size);
  for (Eigen::Index i = 0; i < size; ++i)
    tmp[i] = (in != nullptr ? f * (*in)[i] : 0.0) + (mask == nullptr || mask[i] != 0 ? alpha : 0.0);
  const double s = tmp.sum();
  if (s > 0.0 && std::isfinite(s))
    for (Eigen::Index i = 0; i < size; ++i) out[i] = tmp[i] / s;
}

void map_m_step(const ExpectedCounts& counts, const LearningData& data, JointController& controller,
                const MapPrior& prior) {
  // Normalization to K: true counts = counts * exp(log_scale), total weight = exp(log_objective);
  // log_scale <= log_objective (the largest term against the sum), so f <= K.
  const double f = counts.log_objective == ExpectedCounts::kNoTerms
                       ? 0.0
                       : static_cast<double>(data.episodes) * std::exp(counts.log_scale - counts.log_objective);
  const double alpha = prior.alpha;
  Eigen::VectorXd tmp;
  for (std::size_t n = 0; n < controller.agents.size(); ++n) {
    Controller& c = controller.agents[n];
    const AgentCounts& a = counts.agents[n];
    const int Q = c.nodes(), O = c.observations(), M = c.actions();
    const std::uint8_t* first = prior.valid_first != nullptr ? (*prior.valid_first)[n].data() : nullptr;
    const std::uint8_t* valid = prior.valid != nullptr ? (*prior.valid)[n].data() : nullptr;
    // Each block's own scale (e_step.hpp, "Block scales"): 2^exponent, 1 for well-scaled data.
    const double f0 = std::ldexp(f, a.first_exponent);
    {
      const Eigen::VectorXd mu = a.mu;
      map_row(&mu, f0, alpha, nullptr, c.mu, tmp);
    }
    for (int q = 0; q < Q; ++q) {
      const Eigen::RowVectorXd in = a.lambda0.row(q);
      map_row(&in, f0, alpha, first, c.lambda0.row(q), tmp);
    }
    std::vector<int> slot(static_cast<std::size_t>(O), -1);
    const auto& seen = data.seen_observations[n];
    for (std::size_t s = 0; s < seen.size(); ++s) slot[static_cast<std::size_t>(seen[s])] = static_cast<int>(s);
    for (int o = 0; o < O; ++o) {
      const std::uint8_t* mask = valid != nullptr ? valid + static_cast<std::ptrdiff_t>(o) * M : nullptr;
      const int s = slot[static_cast<std::size_t>(o)];
      for (int q = 0; q < Q; ++q) {
        if (s >= 0) {
          const Eigen::RowVectorXd d_in = a.delta_block(s).row(q), l_in = a.lambda_block(s).row(q);
          const double fs = std::ldexp(f, a.block_exponent[static_cast<std::size_t>(s)]);
          map_row(&d_in, fs, alpha, nullptr, c.delta_block(o).row(q), tmp);
          map_row(&l_in, fs, alpha, mask, c.lambda_block(o).row(q), tmp);
        } else {  // never seen at j >= 1: the prior alone
          map_row<Eigen::RowVectorXd>(nullptr, f, alpha, nullptr, c.delta_block(o).row(q), tmp);
          map_row<Eigen::RowVectorXd>(nullptr, f, alpha, mask, c.lambda_block(o).row(q), tmp);
        }
      }
    }
  }
}

template <class Row>
double sum_log(const Row& row, const std::uint8_t* mask) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < row.size(); ++i)
    if (mask == nullptr || mask[i] != 0) s += std::log(row[i]);
  return s;
}

}  // namespace

void m_step(const ExpectedCounts& counts, const LearningData& data, JointController& controller,
            const MapPrior& prior) {
  if (counts.agents.size() != controller.agents.size())
    throw std::invalid_argument("m_step: counts and controller have different numbers of agents");
  check_prior(prior, controller);
  if (prior.alpha > 0.0) {
    map_m_step(counts, data, controller, prior);
    return;
  }
  for (std::size_t n = 0; n < controller.agents.size(); ++n) {
    Controller& c = controller.agents[n];
    const AgentCounts& a = counts.agents[n];
    const int Q = c.nodes();
    normalize_row(a.mu.transpose(), c.mu.transpose());
    for (int q = 0; q < Q; ++q) normalize_row(a.lambda0.row(q), c.lambda0.row(q));
    const auto& seen = data.seen_observations[n];
    for (std::size_t s = 0; s < seen.size(); ++s)
      for (int q = 0; q < Q; ++q) {
        const int si = static_cast<int>(s);
        normalize_row(a.delta_block(si).row(q), c.delta_block(seen[s]).row(q));
        normalize_row(a.lambda_block(si).row(q), c.lambda_block(seen[s]).row(q));
      }
  }
}

double map_log_prior(const JointController& controller, const MapPrior& prior) {
  check_prior(prior, controller);
  if (prior.alpha == 0.0) return 0.0;
  double s = 0.0;
  for (std::size_t n = 0; n < controller.agents.size(); ++n) {
    const Controller& c = controller.agents[n];
    const int Q = c.nodes(), O = c.observations(), M = c.actions();
    const std::uint8_t* first = prior.valid_first != nullptr ? (*prior.valid_first)[n].data() : nullptr;
    const std::uint8_t* valid = prior.valid != nullptr ? (*prior.valid)[n].data() : nullptr;
    s += sum_log(c.mu, nullptr);
    for (int q = 0; q < Q; ++q) s += sum_log(c.lambda0.row(q), first);
    for (int o = 0; o < O; ++o)
      for (int q = 0; q < Q; ++q) {
        s += sum_log(c.delta_block(o).row(q), nullptr);
        s += sum_log(c.lambda_block(o).row(q), valid != nullptr ? valid + static_cast<std::ptrdiff_t>(o) * M : nullptr);
      }
  }
  return prior.alpha * s;
}

}  // namespace learning
