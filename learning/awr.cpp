#include "learning/valid_sets.hpp"
#include "learning/awr.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace learning {

namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

// Probability 1 on the largest total (strictly greater: ties to the lowest index), or the totals
// normalized; a row without weight is uniform over the valid entries of `mask` (all entries
// when mask is null or has none valid).
void set_row(Eigen::Ref<Eigen::RowVectorXd> row, const double* totals, bool greedy, const std::uint8_t* mask) {
  const auto M = row.size();
  row.setZero();
  double sum = 0.0;
  int best = -1;
  double best_total = 0.0;
  for (Eigen::Index m = 0; m < M; ++m) {
    sum += totals[m];
    if (totals[m] > best_total) {
      best_total = totals[m];
      best = static_cast<int>(m);
    }
  }
  if (best >= 0) {
    if (greedy) {
      row(best) = 1.0;
    } else {
      for (Eigen::Index m = 0; m < M; ++m) row(m) = totals[m] / sum;
    }
    return;
  }
  set_uniform_over_valid(row, mask);
}

}  // namespace

void validate(const AwrSettings& s) {
  if (!(s.beta > 0.0)) throw std::invalid_argument("awr: beta must be > 0 (+inf: the frequency limit), got " + std::to_string(s.beta));
  if (!(s.w_max > 0.0 && std::isfinite(s.w_max)))
    throw std::invalid_argument("awr: w_max must be a finite number > 0, got " + std::to_string(s.w_max));
}

AwrWeights awr_weights(const LearningData& d, const AwrSettings& settings) {
  validate(settings);
  const auto N = sz(d.agents);
  const std::size_t J = d.total_decisions();
  AwrWeights out;
  out.return_to_go.assign(J, 0.0);
  // G at each epoch: G_e = R_e + gamma^(tau_{e+1} - tau_e) G_{e+1}. Epoch e holds the rewards in
  // (tau_e, tau_{e+1}] (epoch 0 also those at time 0), so G_e is the sum over the rewards at
  // times > tau_e (>= 0 for e = 0) of gamma^(t_r - tau_e) r: the return-to-go of a decision at tau_e.
  std::vector<double> g;
  for (std::size_t k = 0; k < d.episodes; ++k) {
    const std::size_t b = d.epoch_begin[k], e_end = d.epoch_begin[k + 1];
    g.assign(e_end - b, 0.0);
    for (std::size_t e = e_end; e-- > b;) {
      double next = 0.0;
      if (e + 1 < e_end) next = std::pow(d.gamma, d.epoch_time[e + 1] - d.epoch_time[e]) * g[e + 1 - b];
      g[e - b] = d.reward[e] + next;
    }
    // Agent n's decisions (j_n(e-1), j_n(e)] are taken at tau_e.
    for (std::size_t n = 0; n < N; ++n) {
      const std::size_t first = d.decision_begin[k * N + n];
      int previous = -1;
      for (std::size_t e = b; e < e_end; ++e) {
        const int j = d.last[e * N + n];
        for (int i = previous + 1; i <= j; ++i) out.return_to_go[first + sz(i)] = g[e - b];
        previous = std::max(previous, j);
      }
    }
  }
  // V(o) per agent and observation.
  out.baseline.assign(J, 0.0);
  for (std::size_t n = 0; n < N; ++n) {
    const auto O = sz(d.observations[n]);
    std::vector<double> sum(O, 0.0);
    std::vector<std::size_t> count(O, 0);
    for (std::size_t k = 0; k < d.episodes; ++k)
      for (std::size_t i = d.decision_begin[k * N + n]; i < d.decision_begin[k * N + n + 1]; ++i) {
        sum[sz(d.observation[i])] += out.return_to_go[i];
        ++count[sz(d.observation[i])];
      }
    for (std::size_t k = 0; k < d.episodes; ++k)
      for (std::size_t i = d.decision_begin[k * N + n]; i < d.decision_begin[k * N + n + 1]; ++i) {
        const auto o = sz(d.observation[i]);
        out.baseline[i] = sum[o] / static_cast<double>(count[o]);
      }
  }
  out.advantage.resize(J);
  double squares = 0.0;
  for (std::size_t i = 0; i < J; ++i) {
    out.advantage[i] = out.return_to_go[i] - out.baseline[i];
    squares += out.advantage[i] * out.advantage[i];
  }
  out.scale = J > 0 ? std::sqrt(squares / static_cast<double>(J)) : 0.0;
  out.weight.resize(J);
  const bool flat = std::isinf(settings.beta) || out.scale == 0.0;  // the limit: every exponent 0
  for (std::size_t i = 0; i < J; ++i) {
    const double x = flat ? 0.0 : out.advantage[i] / (settings.beta * out.scale);
    out.weight[i] = std::min(std::exp(x), settings.w_max);
  }
  return out;
}

JointController awr_controller(const LearningData& d, const AwrSettings& settings) {
  const AwrWeights w = awr_weights(d, settings);
  const auto N = sz(d.agents);
  JointController out;
  for (std::size_t n = 0; n < N; ++n) {
    const auto O = sz(d.observations[n]), M = sz(d.actions[n]);
    const std::uint8_t* mask = d.has_valid_sets() && !d.valid[n].empty() ? d.valid[n].data() : nullptr;
    std::vector<double> totals(O * M, 0.0), first(M, 0.0);
    for (std::size_t k = 0; k < d.episodes; ++k) {
      const std::size_t b = d.decision_begin[k * N + n], end = d.decision_begin[k * N + n + 1];
      for (std::size_t i = b; i < end; ++i) {
        const auto o = sz(d.observation[i]), m = sz(d.action[i]);
        totals[o * M + m] += w.weight[i];
        if (i == b) first[m] += w.weight[i];
      }
    }
    Controller c({1, static_cast<int>(O), static_cast<int>(M)});  // mu = delta = 1
    set_row(c.lambda0.row(0), first.data(), settings.greedy, nullptr);
    for (std::size_t o = 0; o < O; ++o)
      set_row(c.lambda_block(static_cast<int>(o)).row(0), totals.data() + o * M, settings.greedy, mask ? mask + o * M : nullptr);
    out.agents.push_back(std::move(c));
  }
  return out;
}

}  // namespace learning
