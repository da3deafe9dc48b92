#include "learning/valid_sets.hpp"
#include "learning/frequency_baseline.hpp"

#include <stdexcept>
#include <string>

namespace learning {

namespace {

// The index of the largest count, the lowest index among ties; -1 when every count is 0.
int most_frequent(const std::vector<std::size_t>& counts, std::size_t begin, std::size_t size) {
  int best = -1;
  std::size_t best_count = 0;
  for (std::size_t m = 0; m < size; ++m)
    if (counts[begin + m] > best_count) {  // strictly greater: an earlier index wins a tie
      best_count = counts[begin + m];
      best = static_cast<int>(m);
    }
  return best;
}

// Probability 1 on `chosen`, or (chosen = -1) uniform over the valid entries of `mask`
// (all entries when mask is null or has none valid).
void set_row(Eigen::Ref<Eigen::RowVectorXd> row, int chosen, const std::uint8_t* mask) {
  row.setZero();
  if (chosen >= 0) {
    row(chosen) = 1.0;
    return;
  }
  set_uniform_over_valid(row, mask);
}

}  // namespace

JointController frequency_controller(const LearningData& data, const std::vector<std::vector<std::uint8_t>>& valid_actions) {
  const auto N = static_cast<std::size_t>(data.agents);
  if (!valid_actions.empty() && valid_actions.size() != N)
    throw std::invalid_argument("frequency_controller: " + std::to_string(valid_actions.size()) +
                                " valid-action masks for " + std::to_string(N) + " agents");
  JointController out;
  for (std::size_t n = 0; n < N; ++n) {
    const auto O = static_cast<std::size_t>(data.observations[n]), M = static_cast<std::size_t>(data.actions[n]);
    const std::uint8_t* mask = nullptr;
    if (!valid_actions.empty() && !valid_actions[n].empty()) {
      if (valid_actions[n].size() != O * M)
        throw std::invalid_argument("frequency_controller: agent " + std::to_string(n) + "'s valid-action mask has " +
                                    std::to_string(valid_actions[n].size()) + " entries, expected observations x actions = " +
                                    std::to_string(O * M));
      mask = valid_actions[n].data();
    }
    std::vector<std::size_t> counts(O * M, 0), first_counts(M, 0);
    for (std::size_t k = 0; k < data.episodes; ++k) {
      const std::size_t b = data.decision_begin[k * N + n], end = data.decision_begin[k * N + n + 1];
      for (std::size_t i = b; i < end; ++i) {
        const auto o = static_cast<std::size_t>(data.observation[i]), m = static_cast<std::size_t>(data.action[i]);
        if (mask && !mask[o * M + m])
          throw std::invalid_argument("frequency_controller: agent " + std::to_string(n) + " chose macro-action " +
                                      std::to_string(m) + " at observation " + std::to_string(o) +
                                      ", outside that observation's valid set");
        ++counts[o * M + m];
        if (i == b) ++first_counts[m];
      }
    }
    Controller c({1, static_cast<int>(O), static_cast<int>(M)});  // uniform rows; mu = delta = 1
    set_row(c.lambda0.row(0), most_frequent(first_counts, 0, M), nullptr);
    for (std::size_t o = 0; o < O; ++o)
      set_row(c.lambda.row(static_cast<Eigen::Index>(o)), most_frequent(counts, o * M, M), mask ? mask + o * M : nullptr);
    out.agents.push_back(std::move(c));
  }
  return out;
}

}  // namespace learning
