#pragma once
// Internal: the scaled forward recursion of one agent over its decisions in one episode
// (docs/learning.md, "PoEM"): alpha_0(q) = mu(q) lambda0(q, m_0); alpha_j(q') = sum_q alpha_{j-1}(q)
// delta(q, o_j, q') lambda(q', o_j, m_j). Each alpha_j is stored normalized (alphahat_j, sums
// to 1) with its normalizer s_j; log L(j) = sum_{i <= j} log s_i.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "learning/controller.hpp"
#include "learning/kernels.hpp"

namespace learning::detail {

// One agent's decisions in one episode: o_j, m_j and, for the counts, the slot of o_j in the
// agent's seen observations (LearningData::observation_slot; may be empty where unused).
struct AgentDecisions {
  std::span<const int> observation, action, slot;
  std::size_t size() const { return observation.size(); }
  // The first j decisions (the backward pass starts at the last one with a weight).
  AgentDecisions first(std::size_t j) const {
    return {observation.first(j), action.first(j), slot.empty() ? slot : slot.first(j)};
  }
};

// Agent n's decisions in episode k of `d` (a LearningData).
template <class Data>
AgentDecisions decisions_of(const Data& d, std::size_t k, std::size_t n) {
  const std::size_t i = k * static_cast<std::size_t>(d.agents) + n, b = d.decision_begin[i],
                    J = d.decision_begin[i + 1] - b;
  const std::span<const int> slots(d.observation_slot);
  return {std::span<const int>(d.observation).subspan(b, J), std::span<const int>(d.action).subspan(b, J),
          slots.size() == d.observation.size() ? slots.subspan(b, J) : std::span<const int>()};
}

// The forward messages of one agent's decisions: row j holds alphahat_j in its first |Q| columns
// (rows of a scratch matrix as wide as the widest controller).
using AlphaRows = Eigen::Ref<RowMatrix, 0, Eigen::OuterStride<>>;
using ConstAlphaRows = Eigen::Ref<const RowMatrix, 0, Eigen::OuterStride<>>;

// Row j of `alpha` receives alphahat_j, scale[j] s_j and log_l[j] log L(j), for j < dec.size()
// (alpha needs that many rows and |Q| columns). Returns the number of decisions with L(j) > 0;
// from there on log_l is -inf and the alpha rows are undefined. QN: |Q| fixed at compile time,
// or Eigen::Dynamic (kernels.hpp; the same arithmetic either way).
template <int QN>
std::size_t forward_n(const Controller& c, const AgentDecisions& dec, AlphaRows alpha, std::span<double> scale,
                      std::span<double> log_l) {
  const std::size_t J = dec.size();
  if (J == 0) return 0;
  eigen_assert(alpha.rows() >= static_cast<Eigen::Index>(J) && alpha.cols() >= c.nodes() && scale.size() >= J &&
               log_l.size() >= J);
  const int Q = c.nodes();
  const auto row = [&](std::size_t j) { return VecMap<QN>(alpha.row(static_cast<Eigen::Index>(j)).data(), Q); };
  row(0) = c.mu.cwiseProduct(column_map<QN>(c.lambda0, dec.action[0]));
  double s = seq_sum(row(0));
  // The unnormalized next message: a local vector (in registers) when QN is fixed (unused otherwise).
  Vec<QN == Eigen::Dynamic ? 1 : QN> local;
  std::size_t alive = 0;
  double log_sum = 0.0;
  for (std::size_t j = 0;; ++j) {
    VecMap<QN> a = row(j);
    if (!(s > 0.0)) break;
    normalize_by(a, s);
    log_sum += std::log(s);
    scale[j] = s;
    log_l[j] = log_sum;
    alive = j + 1;
    if (j + 1 == J) break;
    // alpha_{j+1} = (D^T alphahat_j) .* lambda(., o, m): the sum of D's rows in row order.
    const int o = dec.observation[j + 1], m = dec.action[j + 1];
    const BlockMap<QN> D = square_map<QN>(c.delta_block(o));
    const auto lambda_m = column_map<QN>(c.lambda_block(o), m);
    VecMap<QN> next = row(j + 1);
    if constexpr (QN == Eigen::Dynamic) {
      rows_times<QN>(D, a, next);
      next = next.cwiseProduct(lambda_m);
    } else {
      rows_times<QN>(D, a, local);
      next = local.cwiseProduct(lambda_m);
    }
    s = seq_sum(next);
  }
  for (std::size_t j = alive; j < J; ++j) {
    log_l[j] = -std::numeric_limits<double>::infinity();
    scale[j] = 0.0;
  }
  return alive;
}

// Calls f(std::integral_constant<int, QN>{}) with QN = Q for |Q| <= 12 and 16 (the kernels then
// keep their vectors in registers), Eigen::Dynamic otherwise.
template <class F>
decltype(auto) with_nodes(int Q, F&& f) {
  switch (Q) {
#define MACDEC_NODES_CASE(n) \
  case n: return f(std::integral_constant<int, n>{});
    MACDEC_NODES_CASE(1) MACDEC_NODES_CASE(2) MACDEC_NODES_CASE(3) MACDEC_NODES_CASE(4) MACDEC_NODES_CASE(5)
    MACDEC_NODES_CASE(6) MACDEC_NODES_CASE(7) MACDEC_NODES_CASE(8) MACDEC_NODES_CASE(9) MACDEC_NODES_CASE(10)
    MACDEC_NODES_CASE(11) MACDEC_NODES_CASE(12) MACDEC_NODES_CASE(16)
#undef MACDEC_NODES_CASE
    default: return f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

inline std::size_t forward(const Controller& c, const AgentDecisions& dec, AlphaRows alpha, std::span<double> scale,
                           std::span<double> log_l) {
  return with_nodes(c.nodes(), [&](auto qn) { return forward_n<decltype(qn)::value>(c, dec, alpha, scale, log_l); });
}

// Scratch for running forward() over every agent of every episode of `d`: alpha rows of the
// widest controller, per-decision scales, and log L for all decisions of one episode.
struct ForwardScratch {
  RowMatrix alpha;
  std::vector<double> scale, log_l;
  template <class Data, class Joint>
  ForwardScratch(const Data& d, const Joint& controller) {
    Eigen::Index stride = 1;
    for (const auto& c : controller.agents) stride = std::max<Eigen::Index>(stride, c.nodes());
    alpha = RowMatrix::Zero(static_cast<Eigen::Index>(std::max<std::size_t>(1, d.max_agent_decisions)), stride);
    scale.assign(static_cast<std::size_t>(alpha.rows()), 0.0);
    log_l.assign(std::max<std::size_t>(1, d.max_episode_decisions), 0.0);
  }
};

}  // namespace learning::detail
