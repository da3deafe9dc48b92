#include "learning/row_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

#include "engine/random_stream.hpp"

namespace learning {

namespace {

// A row: (agent, observation), kFirstDecision for lambda0.
using RowKey = std::pair<int, int>;

// The paired gain of `candidate` over `base` (same seeds, episode by episode): mean and t.
// sd = 0 with a nonzero mean (every episode gains the same) counts as an infinite t.
std::pair<double, double> paired_gain(const std::vector<double>& candidate, const std::vector<double>& base) {
  const std::size_t n = base.size();
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += candidate[k] - base[k];
  const double mean = sum / static_cast<double>(n);
  double ss = 0.0;
  for (std::size_t k = 0; k < n; ++k) ss += (candidate[k] - base[k] - mean) * (candidate[k] - base[k] - mean);
  const double sd = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : 0.0;
  if (sd == 0.0) return {mean, mean == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), mean)};
  return {mean, mean / (sd / std::sqrt(static_cast<double>(n)))};
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

const std::uint8_t* mask_of(std::span<const ActionRestriction> restrictions, const RowKey& key, int actions) {
  if (restrictions.empty()) return nullptr;
  const ActionRestriction& r = restrictions[static_cast<std::size_t>(key.first)];
  const ValidMask& mask = key.second == RowChange::kFirstDecision ? r.lambda0 : r.lambda;
  if (mask.empty()) return nullptr;
  return mask.data() + (key.second == RowChange::kFirstDecision ? 0 : static_cast<std::size_t>(key.second) * actions);
}

// The row's choice: its largest entry, the lowest index on ties.
int choice_of(const RowMatrix& rows, Eigen::Index r) {
  int best = 0;
  for (int m = 1; m < rows.cols(); ++m)
    if (rows(r, m) > rows(r, best)) best = m;
  return best;
}

// The storage row of `key` in agent key.first's controller (one node).
std::pair<RowMatrix*, Eigen::Index> storage(JointController& c, const RowKey& key) {
  Controller& a = c.agents[static_cast<std::size_t>(key.first)];
  if (key.second == RowChange::kFirstDecision) return {&a.lambda0, 0};
  return {&a.lambda, key.second};
}

void set_deterministic(JointController& c, const RowKey& key, int action) {
  auto [rows, r] = storage(c, key);
  rows->row(r).setZero();
  (*rows)(r, action) = 1.0;
}

}  // namespace

void validate(const RowSearchSettings& s) {
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("rowsearch: " + field + " must be " + what);
  };
  if (s.rounds < 0) bad("rounds", ">= 0, got " + std::to_string(s.rounds));
  if (s.rows < 1) bad("rows", ">= 1, got " + std::to_string(s.rows));
  if (s.screen_episodes < 2) bad("screen_episodes", ">= 2");
  if (s.validation_episodes < 1) bad("validation_episodes", ">= 1");
  if (s.max_changes < 1) bad("max_changes", ">= 1, got " + std::to_string(s.max_changes));
  if (!std::isfinite(s.min_t)) bad("min_t", "finite");
}

RowSearchSeeds row_search_seeds(std::uint64_t seed, int round) {
  const auto r = static_cast<std::uint64_t>(round);
  const std::uint64_t screening[] = {r, 1}, validation[] = {r, 2};
  return {engine::derive_seed(seed, screening), engine::derive_seed(seed, validation)};
}

std::vector<double> episode_returns(const Dataset& dataset) {
  std::vector<double> g;
  g.reserve(dataset.episodes.size());
  for (const auto& e : dataset.episodes) g.push_back(discounted_return(e, dataset.header.gamma));
  return g;
}

RowSearchResult run_row_search(const JointController& init, std::span<const ActionRestriction> restrictions,
                               const EpisodeSource& source, const RowSearchSettings& settings, std::uint64_t seed,
                               engine::ThreadPool& pool, const std::function<void(const RowSearchRound&)>& on_round) {
  validate(settings);
  validate(init);
  for (const auto& c : init.agents)
    if (c.nodes() != 1)
      throw std::invalid_argument("rowsearch: the init controller must be reactive (1 node), it has " +
                                  std::to_string(c.nodes()));
  if (!restrictions.empty() && restrictions.size() != init.agents.size())
    throw std::invalid_argument("rowsearch: " + std::to_string(restrictions.size()) + " restrictions for " +
                                std::to_string(init.agents.size()) + " agents");
  RowSearchResult result;
  result.start = init;
  JointController theta = init;
  auto returns = [&](const JointController& c, std::uint64_t s, std::size_t count) {
    result.simulated_episodes += count;
    return episode_returns(source.run(c, 0.0, s, count, pool));
  };
  for (int round = 0; round < settings.rounds; ++round) {
    RowSearchRound log;
    log.round = round;
    const RowSearchSeeds seeds = row_search_seeds(seed, round);
    // 1. theta_r on the screening seeds: returns and the rows' decision counts.
    const Dataset screened = source.run(theta, 0.0, seeds.screening, settings.screen_episodes, pool);
    result.simulated_episodes += settings.screen_episodes;
    const std::vector<double> base = episode_returns(screened);
    log.screen_value = mean_of(base);
    std::map<RowKey, std::size_t> decided;
    for (const auto& e : screened.episodes) {
      std::vector<bool> first(theta.agents.size(), true);
      for (const auto& d : e.decisions) {
        const auto n = static_cast<std::size_t>(d.agent);
        ++decided[{d.agent, first[n] ? RowChange::kFirstDecision : d.observation}];
        first[n] = false;
      }
    }
    // 2. The R rows that decided most; the map's order breaks ties.
    std::vector<std::pair<RowKey, std::size_t>> rows(decided.begin(), decided.end());
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    if (rows.size() > static_cast<std::size_t>(settings.rows)) rows.resize(static_cast<std::size_t>(settings.rows));
    // 3. Every other valid choice of each row, scored on the same seeds; the best passing per row.
    std::vector<RowChange> passed;
    for (const auto& [key, count] : rows) {
      (void)count;
      auto [rows_of_theta, r] = storage(theta, key);
      const int current = choice_of(*rows_of_theta, r);
      const bool deterministic = (*rows_of_theta)(r, current) == 1.0;
      const std::uint8_t* mask = mask_of(restrictions, key, theta.agents[static_cast<std::size_t>(key.first)].actions());
      std::optional<RowChange> best;
      for (int m = 0; m < rows_of_theta->cols(); ++m) {
        if ((mask != nullptr && mask[m] == 0) || (deterministic && m == current)) continue;
        JointController candidate = theta;
        set_deterministic(candidate, key, m);
        const auto [gain, t] = paired_gain(returns(candidate, seeds.screening, settings.screen_episodes), base);
        ++log.candidates;
        if (t >= settings.min_t && gain > 0.0 && (!best || gain > best->gain))
          best = RowChange{key.first, key.second, m, gain, t};
      }
      if (best) passed.push_back(*best);
    }
    log.passed = static_cast<int>(passed.size());
    std::stable_sort(passed.begin(), passed.end(), [](const RowChange& a, const RowChange& b) { return a.gain > b.gain; });
    if (passed.size() > static_cast<std::size_t>(settings.max_changes))
      passed.resize(static_cast<std::size_t>(settings.max_changes));
    // 4. Greedy on fresh common seeds: each change joins if it beats the changes accepted so far.
    std::vector<double> kept = returns(theta, seeds.validation, settings.validation_episodes);
    log.validation_before = mean_of(kept);
    for (const RowChange& change : passed) {
      JointController trial = theta;
      set_deterministic(trial, {change.agent, change.observation}, change.action);
      std::vector<double> v = returns(trial, seeds.validation, settings.validation_episodes);
      if (mean_of(v) > mean_of(kept)) {
        theta = std::move(trial);
        kept = std::move(v);
        log.accepted.push_back(change);
      }
    }
    log.validation_after = mean_of(kept);
    log.simulated_episodes = result.simulated_episodes;
    const bool stop = log.accepted.empty();
    if (on_round) on_round(log);
    result.rounds.push_back(std::move(log));
    if (stop) break;
  }
  result.controller = std::move(theta);
  return result;
}

}  // namespace learning
