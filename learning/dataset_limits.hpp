#pragma once
// Limits of what a dataset may hold, so that a file cannot make the loader or the learners
// allocate without bound or compute infinities: the size of an agent's observation x
// macro-action table, behaviour probabilities whose inverse (the importance weight) must be
// finite, and reward sums that must stay finite.
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/decision_log.hpp"
#include "learning/dataset_rule_error.hpp"
#include "learning/memory_estimate.hpp"

namespace learning {

// Throws a std::invalid_argument naming `where` when observations x actions exceeds
// kMaxAgentTableCells, with the memory that the tables of one controller node would need.
inline void check_table_size(const std::string& where, long long observations, long long actions) {
  const double cells = static_cast<double>(observations) * static_cast<double>(actions);
  if (cells > static_cast<double>(kMaxAgentTableCells))
    throw std::invalid_argument(where + ": " + std::to_string(observations) + " observations x " +
                                std::to_string(actions) + " macro-actions need about " + format_bytes(8.0 * cells) +
                                " per controller node and more for learning; at most " +
                                std::to_string(kMaxAgentTableCells) + " cells per agent are accepted");
}

// The importance weight 1/p must be finite (1e-320 is positive, but 1/p overflows). `field()`
// gives the value's path, built only when the check fails (it runs for every decision).
template <class Field>
void check_probability_finite(const Field& field, double p) {
  if (!(p >= std::numeric_limits<double>::min()) || !std::isfinite(1.0 / p) || !std::isfinite(std::log(p))) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", p);
    throw DatasetRuleError(field(), "behaviour probability " + std::string(text) +
                                      " is so small that its importance weight 1/p is not finite");
  }
}

// Every partial sum of an episode's rewards must be finite (the returns are sums of them).
inline void check_reward_sum(const engine::EpisodeLog& e) {
  double sum = 0.0;
  for (std::size_t i = 0; i < e.rewards.size(); ++i) {
    sum += e.rewards[i].value;
    if (!std::isfinite(sum))
      throw DatasetRuleError("rewards[" + std::to_string(i) + "][1]",
                             "the rewards of the episode sum past the largest double (1.8e308)");
  }
}

}  // namespace learning
