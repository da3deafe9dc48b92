#include "learning/episode_source.hpp"

#include <cmath>
#include <vector>

namespace learning {

double discounted_return(const engine::EpisodeLog& episode, double gamma) {
  double g = 0.0;
  for (const auto& r : episode.rewards) g += std::pow(gamma, r.time) * r.value;
  return g;
}

ReturnStatistic mean_return(const Dataset& dataset) {
  ReturnStatistic s;
  s.episodes = dataset.episodes.size();
  if (s.episodes == 0) return s;
  std::vector<double> g;
  g.reserve(s.episodes);
  for (const auto& e : dataset.episodes) g.push_back(discounted_return(e, dataset.header.gamma));
  double sum = 0.0;
  for (double v : g) sum += v;
  const double n = static_cast<double>(s.episodes);
  s.mean = sum / n;
  if (s.episodes > 1) {
    double ss = 0.0;
    for (double v : g) ss += (v - s.mean) * (v - s.mean);
    s.se = std::sqrt(ss / (n - 1.0)) / std::sqrt(n);
  }
  return s;
}

std::function<double(const JointController&, std::uint64_t, std::size_t)> rollout_mean_return(
    const EpisodeSource& source, engine::ThreadPool& pool) {
  return [&source, &pool](const JointController& c, std::uint64_t seed, std::size_t episodes) {
    return mean_return(source.run(c, 0.0, seed, episodes, pool)).mean;
  };
}

}  // namespace learning
