#include "learning/off_policy.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "learning/forward.hpp"
#include "learning/log_sum.hpp"

namespace learning {

namespace {

using detail::kNegInf;
using detail::LogSum;

}  // namespace

OffPolicyValue evaluate_off_policy(const LearningData& d, const JointController& controller) {
  check_compatible(d, controller);
  validate(controller);
  const auto N = static_cast<std::size_t>(d.agents);
  detail::ForwardScratch scratch(d, controller);
  auto& log_l = scratch.log_l;
  LogSum positive, negative, weights, squares, contributions, contribution_squares;
  for (std::size_t k = 0; k < d.episodes; ++k) {
    const std::size_t first = d.decision_begin[k * N];
    double log_weight = 0.0;
    for (std::size_t n = 0; n < N; ++n) {
      const std::size_t b = d.decision_begin[k * N + n], J = d.decision_begin[k * N + n + 1] - b;
      detail::forward(controller.agents[n], detail::decisions_of(d, k, n), scratch.alpha, scratch.scale,
                      std::span(log_l).subspan(b - first, J));
      if (J > 0) log_weight += log_l[b - first + J - 1] - d.log_behaviour[b + J - 1];
    }
    weights.add(log_weight);
    squares.add(2.0 * log_weight);
    LogSum pk, nk;  // this episode's positive and negative terms
    for (std::size_t e = d.epoch_begin[k]; e < d.epoch_begin[k + 1]; ++e) {
      const double r = d.reward[e];
      if (r == 0.0) continue;
      double lt = d.log_discount[e] + std::log(std::abs(r)) - d.log_behaviour_epoch[e];
      const int* last = d.last.data() + e * N;
      for (std::size_t n = 0; n < N; ++n)
        if (last[n] >= 0) lt += log_l[d.decision_begin[k * N + n] - first + static_cast<std::size_t>(last[n])];
      (r > 0.0 ? positive : negative).add(lt);
      (r > 0.0 ? pk : nk).add(lt);
    }
    const double lp = pk.log(), ln = nk.log();
    if (lp != ln) {
      const double hi = std::max(lp, ln), lo = std::min(lp, ln);
      const double log_abs = hi + std::log1p(-std::exp(lo - hi));
      contributions.add(log_abs);
      contribution_squares.add(2.0 * log_abs);
    }
  }
  OffPolicyValue out;
  out.episodes = d.episodes;
  const double p = positive.log(), q = negative.log();
  if (p != q) {
    const double hi = std::max(p, q), lo = std::min(p, q);
    out.sign = p > q ? 1 : -1;
    out.log_abs_value = hi + std::log1p(-std::exp(lo - hi)) - std::log(static_cast<double>(std::max<std::size_t>(1, d.episodes)));
    out.value = out.sign * std::exp(out.log_abs_value);
  }
  const double lw = weights.log();
  if (lw != kNegInf) out.effective_sample_size = std::exp(2.0 * lw - squares.log());
  const double lc = contributions.log();
  if (lc != kNegInf) out.contribution_ess = std::exp(2.0 * lc - contribution_squares.log());
  return out;
}

double value_difference(const OffPolicyValue& a, const OffPolicyValue& b) {
  if (std::isfinite(a.value) && std::isfinite(b.value)) return a.value - b.value;
  // Beyond the double range: a - b = sa e^la - sb e^lb.
  if (b.sign == 0) return a.value;
  if (a.sign == 0) return -b.value;
  if (a.sign != b.sign) return a.sign * std::exp(std::max(a.log_abs_value, b.log_abs_value) +
                                                 std::log1p(std::exp(-std::abs(a.log_abs_value - b.log_abs_value))));
  if (a.log_abs_value == b.log_abs_value) return 0.0;
  const double hi = std::max(a.log_abs_value, b.log_abs_value), lo = std::min(a.log_abs_value, b.log_abs_value);
  const double mag = std::exp(hi + std::log(-std::expm1(lo - hi)));
  const int s = a.log_abs_value > b.log_abs_value ? a.sign : -a.sign;
  return s * mag;
}

bool value_less(const OffPolicyValue& a, const OffPolicyValue& b) {
  if (a.sign != b.sign) return a.sign < b.sign;
  if (a.sign == 0) return false;
  return a.sign > 0 ? a.log_abs_value < b.log_abs_value : a.log_abs_value > b.log_abs_value;
}

}  // namespace learning
