#include "learning/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "engine/random_stream.hpp"
#include "learning/forward.hpp"
#include "learning/log_sum.hpp"
#include "learning/sum_trees.hpp"

namespace learning {

namespace {

using detail::kNegInf;
using detail::LogSum;
using detail::LogSumTree;
using detail::ScaledSumTree;
using detail::kLinearRange;

// A value known as the log-sums of its positive and negative parts.
struct Signed {
  int sign = 0;
  double log_abs = kNegInf;
};

Signed difference(double log_positive, double log_negative) {
  if (log_positive == log_negative) return {};  // both -inf, or exact cancellation
  const double hi = std::max(log_positive, log_negative), lo = std::min(log_positive, log_negative);
  return {log_positive > log_negative ? 1 : -1, hi + std::log1p(-std::exp(lo - hi))};
}

// Per-epoch and per-episode quantities of one (data, controller) pair: the forward passes run
// once here, and every estimator and bootstrap resample reads only these.
struct Terms {
  std::vector<double> log_weight;        // per epoch: log w_{k,e}
  std::vector<double> log_abs_term;      // per epoch: log |gamma^(tau_e) R_{k,e}| (-inf when R = 0)
  std::vector<int> term_sign;            // per epoch: sign of R_{k,e}
  std::vector<double> log_final_weight;  // per episode: log W_k
  std::vector<double> episode_return;    // per episode: G_k
  std::vector<double> eq1_positive;      // per episode: log of the positive part of sum_e gamma^tau R w
  std::vector<double> eq1_negative;      // ... and of the negative part
};

Terms compute_terms(const LearningData& d, const JointController& controller) {
  const auto N = static_cast<std::size_t>(d.agents);
  detail::ForwardScratch scratch(d, controller);
  auto& log_l = scratch.log_l;
  Terms t;
  t.log_weight.resize(d.total_epochs());
  t.log_abs_term.resize(d.total_epochs());
  t.term_sign.resize(d.total_epochs());
  for (std::size_t k = 0; k < d.episodes; ++k) {
    const std::size_t first = d.decision_begin[k * N];
    for (std::size_t n = 0; n < N; ++n) {
      const std::size_t b = d.decision_begin[k * N + n], J = d.decision_begin[k * N + n + 1] - b;
      detail::forward(controller.agents[n], detail::decisions_of(d, k, n), scratch.alpha, scratch.scale,
                      std::span(log_l).subspan(b - first, J));
    }
    LogSum positive, negative;
    double episode_return = 0.0;
    for (std::size_t e = d.epoch_begin[k]; e < d.epoch_begin[k + 1]; ++e) {
      double lw = -d.log_behaviour_epoch[e];
      const int* last = d.last.data() + e * N;
      for (std::size_t n = 0; n < N; ++n)
        if (last[n] >= 0) lw += log_l[d.decision_begin[k * N + n] - first + static_cast<std::size_t>(last[n])];
      t.log_weight[e] = lw;
      const double r = d.reward[e];
      t.term_sign[e] = r > 0.0 ? 1 : (r < 0.0 ? -1 : 0);
      t.log_abs_term[e] = r == 0.0 ? kNegInf : d.log_discount[e] + std::log(std::abs(r));
      episode_return += std::exp(d.log_discount[e]) * r;
      if (r != 0.0) (r > 0.0 ? positive : negative).add(t.log_abs_term[e] + lw);
    }
    t.log_final_weight.push_back(d.epoch_begin[k + 1] > d.epoch_begin[k] ? t.log_weight[d.epoch_begin[k + 1] - 1]
                                                                          : 0.0);
    t.episode_return.push_back(episode_return);
    t.eq1_positive.push_back(positive.log());
    t.eq1_negative.push_back(negative.log());
  }
  return t;
}

// The outcome of one estimator on the dataset or on a resample.
struct Outcome {
  bool defined = true;
  std::string reason;
  Signed value;
  double log_clip_level = std::numeric_limits<double>::infinity();
};

Outcome undefined(std::string reason) {
  Outcome o;
  o.defined = false;
  o.reason = std::move(reason);
  return o;
}

// Every estimator below takes log m_k, the log multiplicity of each episode: 0 for the dataset
// itself, log(count) in a bootstrap resample (-inf: not drawn). K is the number of draws.

Outcome eq1(const Terms& t, std::span<const double> log_mult) {
  LogSum positive, negative;
  for (std::size_t k = 0; k < log_mult.size(); ++k) {
    if (log_mult[k] == kNegInf) continue;
    positive.add(t.eq1_positive[k] + log_mult[k]);
    negative.add(t.eq1_negative[k] + log_mult[k]);
  }
  Outcome o;
  o.value = difference(positive.log(), negative.log());
  if (o.value.sign != 0) o.value.log_abs -= std::log(static_cast<double>(log_mult.size()));
  return o;
}

Outcome wis(const Terms& t, std::span<const double> log_mult) {
  LogSum positive, negative, weights;
  for (std::size_t k = 0; k < log_mult.size(); ++k) {
    if (log_mult[k] == kNegInf) continue;
    const double lw = t.log_final_weight[k] + log_mult[k];
    weights.add(lw);
    const double g = t.episode_return[k];
    if (g != 0.0) (g > 0.0 ? positive : negative).add(lw + std::log(std::abs(g)));
  }
  const double log_total = weights.log();
  if (log_total == kNegInf)
    return undefined("every episode's weight W_k is 0 (the policy gives some decision of every episode probability 0)");
  Outcome o;
  o.value = difference(positive.log(), negative.log());
  if (o.value.sign != 0) o.value.log_abs -= log_total;
  return o;
}

// log c of the Ionides rule: c = sqrt(K) * (1/K) sum_k W_k = sum_k W_k / sqrt(K).
double ionides_log_clip_level(const Terms& t, std::span<const double> log_mult) {
  LogSum weights;
  for (std::size_t k = 0; k < log_mult.size(); ++k)
    if (log_mult[k] != kNegInf) weights.add(t.log_final_weight[k] + log_mult[k]);
  return weights.log() - 0.5 * std::log(static_cast<double>(log_mult.size()));
}

void clipped_episode(const LearningData& d, const Terms& t, std::size_t k, double log_c, LogSum& positive,
                     LogSum& negative, double log_mult) {
  for (std::size_t e = d.epoch_begin[k]; e < d.epoch_begin[k + 1]; ++e) {
    if (t.term_sign[e] == 0) continue;
    const double lt = t.log_abs_term[e] + std::min(t.log_weight[e], log_c) + log_mult;
    (t.term_sign[e] > 0 ? positive : negative).add(lt);
  }
}

Outcome clipped(const LearningData& d, const Terms& t, std::span<const double> log_mult,
                const std::optional<double>& clip_level) {
  const double log_c = clip_level ? std::log(*clip_level) : ionides_log_clip_level(t, log_mult);
  if (log_c == kNegInf)
    return undefined("the default clip level sqrt(K) x mean W_k is 0: every episode's weight W_k is 0");
  LogSum positive, negative;
  for (std::size_t k = 0; k < log_mult.size(); ++k)
    if (log_mult[k] != kNegInf) clipped_episode(d, t, k, log_c, positive, negative, log_mult[k]);
  Outcome o;
  o.value = difference(positive.log(), negative.log());
  if (o.value.sign != 0) o.value.log_abs -= std::log(static_cast<double>(log_mult.size()));
  o.log_clip_level = log_c;
  return o;
}

// The events of the wpdis sweep, sorted once: every raw reward, and every change of an
// episode's weight (at tau_e, e >= 1, the weight becomes w_{k,e}). At equal times rewards come
// first, since a reward at t sees only the decisions made strictly before t.
struct SweepEvent {
  double time;
  bool is_reward;
  std::size_t episode;
  std::size_t index;  // the raw reward, or the epoch whose weight starts
};

class Wpdis {
 public:
  Wpdis(const LearningData& d, const Terms& t) : d_(d), t_(t) {
    events_.reserve(d.raw_reward_time.size() + d.total_epochs());
    for (std::size_t k = 0; k < d.episodes; ++k) {
      for (std::size_t i = d.raw_reward_begin[k]; i < d.raw_reward_begin[k + 1]; ++i)
        events_.push_back({d.raw_reward_time[i], true, k, i});
      for (std::size_t e = d.epoch_begin[k] + 1; e < d.epoch_begin[k + 1]; ++e)
        events_.push_back({d.epoch_time[e], false, k, e});
    }
    std::stable_sort(events_.begin(), events_.end(), [](const SweepEvent& a, const SweepEvent& b) {
      return a.time < b.time || (a.time == b.time && a.is_reward && !b.is_reward);
    });
    double lo = std::numeric_limits<double>::infinity(), hi = kNegInf;
    for (double lw : t.log_weight)
      if (lw != kNegInf) {
        lo = std::min(lo, lw);
        hi = std::max(hi, lw);
      }
    // log |gamma^t r| of every raw reward, once for all resamples.
    const double log_gamma = std::log(d.gamma);
    reward_log_term_.resize(d.raw_reward_value.size());
    for (std::size_t i = 0; i < d.raw_reward_value.size(); ++i)
      reward_log_term_[i] = d.raw_reward_time[i] * log_gamma + std::log(std::abs(d.raw_reward_value[i]));
    offset_ = hi == kNegInf ? 0.0 : hi;
    linear_ = hi == kNegInf || hi - lo < kLinearRange;
  }

  Outcome operator()(std::span<const double> log_mult) const {
    const std::size_t leaves = std::max<std::size_t>(1, log_mult.size());
    if (linear_) {
      ScaledSumTree tree(leaves, offset_);
      return sweep(tree, log_mult);
    }
    LogSumTree tree(leaves);
    return sweep(tree, log_mult);
  }

 private:
  template <class Tree>
  Outcome sweep(Tree& tree, std::span<const double> log_mult) const {
    // Every episode starts with its epoch-0 weight (that of a reward at t = 0).
    std::vector<double> current(log_mult.size());
    for (std::size_t k = 0; k < log_mult.size(); ++k)
      current[k] = log_mult[k] == kNegInf ? kNegInf : log_mult[k] + t_.log_weight[d_.epoch_begin[k]];
    tree.build(current);
    LogSum positive, negative;
    std::size_t rewards = 0, normalized = 0;
    for (const SweepEvent& ev : events_) {
      const double lm = log_mult[ev.episode];
      if (lm == kNegInf) continue;  // not drawn in this resample
      if (!ev.is_reward) {
        const double next = lm + t_.log_weight[ev.index];
        if (next != current[ev.episode]) {
          current[ev.episode] = next;
          tree.set(ev.episode, next);
        }
        continue;
      }
      ++rewards;
      const double log_normalizer = tree.log_total();
      if (log_normalizer == kNegInf) continue;  // no episode carries weight at this time
      ++normalized;
      const double r = d_.raw_reward_value[ev.index];
      if (r == 0.0) continue;
      const double own = lm + t_.log_weight[d_.raw_reward_epoch[ev.index]];
      const double lt = own - log_normalizer + reward_log_term_[ev.index];
      (r > 0.0 ? positive : negative).add(lt);
    }
    if (rewards > 0 && normalized == 0)
      return undefined("every episode's weight is 0 at the time of every reward (no normalizer)");
    Outcome o;
    o.value = difference(positive.log(), negative.log());
    return o;
  }

  const LearningData& d_;
  const Terms& t_;
  std::vector<SweepEvent> events_;
  std::vector<double> reward_log_term_;
  double offset_ = 0.0;  // the largest finite log w_{k,e}
  bool linear_ = true;   // every finite log w_{k,e} within kLinearRange of offset_
};

// Kish ESS and the largest share of the per-episode weights (given as logs).
void weight_summary(std::span<const double> log_weights, EstimatorValue& out) {
  LogSum total, squares;
  double largest = kNegInf;
  for (double lw : log_weights) {
    total.add(lw);
    squares.add(2.0 * lw);
    largest = std::max(largest, lw);
  }
  const double lt = total.log();
  if (lt == kNegInf) return;
  out.effective_sample_size = std::exp(2.0 * lt - squares.log());
  out.largest_episode_share = std::exp(largest - lt);
}

void check_clip_level(const EstimatorOptions& options) {
  if (options.clip_level && !(*options.clip_level > 0.0))
    throw std::invalid_argument("the clip level c of the clipped estimator must be > 0 (got " +
                                std::to_string(*options.clip_level) + ")");
}

}  // namespace

std::string_view estimator_name(Estimator estimator) {
  switch (estimator) {
    case Estimator::eq1: return "eq1";
    case Estimator::wis: return "wis";
    case Estimator::wpdis: return "wpdis";
    case Estimator::clipped: return "clipped";
  }
  throw std::invalid_argument("unknown estimator");
}

std::vector<Estimator> all_estimators() { return {Estimator::eq1, Estimator::wis, Estimator::wpdis, Estimator::clipped}; }

Estimator parse_estimator(std::string_view name) {
  for (Estimator e : all_estimators())
    if (estimator_name(e) == name) return e;
  throw std::invalid_argument("unknown estimator \"" + std::string(name) + "\" (expected eq1, wis, wpdis or clipped)");
}

std::vector<Estimator> parse_estimators(std::string_view list) {
  std::vector<Estimator> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = list.find(',', begin);
    std::string_view name = list.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
    if (name.empty()) throw std::invalid_argument("empty estimator name in \"" + std::string(list) + "\"");
    const Estimator e = parse_estimator(name);
    if (std::find(out.begin(), out.end(), e) != out.end())
      throw std::invalid_argument("estimator \"" + std::string(name) + "\" given twice");
    out.push_back(e);
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return out;
}

namespace {

Outcome evaluate_one(const LearningData& d, const Terms& t, const Wpdis& wpdis, Estimator estimator,
                     std::span<const double> log_mult, const EstimatorOptions& options) {
  switch (estimator) {
    case Estimator::eq1: return eq1(t, log_mult);
    case Estimator::wis: return wis(t, log_mult);
    case Estimator::wpdis: return wpdis(log_mult);
    case Estimator::clipped: return clipped(d, t, log_mult, options.clip_level);
  }
  throw std::invalid_argument("unknown estimator");
}

EstimatorValue point_value(const LearningData& d, const Terms& t, const Wpdis& wpdis, Estimator estimator,
                           const EstimatorOptions& options) {
  EstimatorValue v;
  v.estimator = estimator;
  v.episodes = d.episodes;
  if (d.episodes == 0) {
    v.defined = false;
    v.reason = "no episodes";
    return v;
  }
  const std::vector<double> ones(d.episodes, 0.0);  // log multiplicity 0: every episode once
  const Outcome o = evaluate_one(d, t, wpdis, estimator, ones, options);
  v.defined = o.defined;
  v.reason = o.reason;
  if (o.defined) {
    v.sign = o.value.sign;
    v.log_abs_value = o.value.log_abs;
    v.value = v.sign == 0 ? 0.0 : v.sign * std::exp(v.log_abs_value);
  }
  if (estimator == Estimator::clipped) {
    v.log_clip_level = o.defined ? o.log_clip_level : kNegInf;
    std::vector<double> clipped_weights(t.log_final_weight);
    for (double& lw : clipped_weights) lw = std::min(lw, v.log_clip_level);
    weight_summary(clipped_weights, v);
  } else {
    weight_summary(t.log_final_weight, v);
  }
  return v;
}

void check_inputs(const LearningData& d, const JointController& controller, const EstimatorOptions& options) {
  check_compatible(d, controller);
  validate(controller);
  check_clip_level(options);
}

// Quantile p of sorted values, linear between order statistics (the nearer one when a
// neighbour is infinite, so that no NaN arises).
double quantile(const std::vector<double>& sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = h - static_cast<double>(lo);
  const double a = sorted[lo], b = sorted[hi];
  if (a == b || frac == 0.0) return a;
  if (!std::isfinite(a) || !std::isfinite(b)) return frac < 0.5 ? a : b;
  return a + frac * (b - a);
}

}  // namespace

EstimatorValue estimate(const LearningData& data, const JointController& executed_policy, Estimator estimator,
                        const EstimatorOptions& options) {
  const Estimator one[] = {estimator};
  return estimate(data, executed_policy, one, options).front();
}

std::vector<EstimatorValue> estimate(const LearningData& data, const JointController& executed_policy,
                                     std::span<const Estimator> estimators, const EstimatorOptions& options) {
  check_inputs(data, executed_policy, options);
  const Terms terms = compute_terms(data, executed_policy);
  const Wpdis wpdis(data, terms);
  std::vector<EstimatorValue> out;
  for (Estimator e : estimators) out.push_back(point_value(data, terms, wpdis, e, options));
  return out;
}

std::vector<EstimateWithInterval> estimate_with_bootstrap(const LearningData& data,
                                                          const JointController& executed_policy,
                                                          std::span<const Estimator> estimators,
                                                          const EstimatorOptions& options,
                                                          const BootstrapOptions& bootstrap) {
  check_inputs(data, executed_policy, options);
  if (bootstrap.resamples == 0) throw std::invalid_argument("the bootstrap needs at least 1 resample");
  if (!(bootstrap.level > 0.0 && bootstrap.level < 1.0))
    throw std::invalid_argument("the bootstrap interval level must be in (0, 1)");
  const Terms terms = compute_terms(data, executed_policy);
  const Wpdis wpdis(data, terms);
  std::vector<EstimateWithInterval> out;
  for (Estimator e : estimators) {
    EstimateWithInterval r;
    r.point = point_value(data, terms, wpdis, e, options);
    r.interval.level = bootstrap.level;
    r.interval.resamples = bootstrap.resamples;
    out.push_back(std::move(r));
  }
  const std::size_t K = data.episodes;
  if (K == 0) {
    for (auto& r : out) r.interval.reason = "no episodes";
    return out;
  }
  std::vector<std::vector<double>> samples(estimators.size());
  std::vector<int> count(K);
  std::vector<double> log_mult(K);
  for (std::size_t b = 0; b < bootstrap.resamples; ++b) {
    // Each resample has its own stream, so resample b does not depend on the others.
    engine::RandomStream stream(bootstrap.seed, {static_cast<std::uint64_t>(b)});
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = 0; i < K; ++i) ++count[static_cast<std::size_t>(stream.uniform_int(0, static_cast<int>(K) - 1))];
    for (std::size_t k = 0; k < K; ++k) log_mult[k] = count[k] > 0 ? std::log(static_cast<double>(count[k])) : kNegInf;
    for (std::size_t i = 0; i < estimators.size(); ++i) {
      const Outcome o = evaluate_one(data, terms, wpdis, estimators[i], log_mult, options);
      if (!o.defined) {
        ++out[i].interval.undefined_resamples;
        continue;
      }
      samples[i].push_back(o.value.sign == 0 ? 0.0 : o.value.sign * std::exp(o.value.log_abs));
    }
  }
  for (std::size_t i = 0; i < estimators.size(); ++i) {
    auto& s = samples[i];
    auto& interval = out[i].interval;
    if (s.empty()) {
      interval.reason = "the estimate is undefined on every bootstrap resample";
      continue;
    }
    std::sort(s.begin(), s.end());
    interval.defined = true;
    interval.lower = quantile(s, (1.0 - bootstrap.level) / 2.0);
    interval.upper = quantile(s, (1.0 + bootstrap.level) / 2.0);
  }
  return out;
}

}  // namespace learning
