#include "learning/epoch_view.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace learning {

double EpochView::value(double gamma) const {
  double v = 0.0;
  for (std::size_t e = 0; e < time.size(); ++e) v += std::pow(gamma, time[e]) * reward[e];
  return v;
}

EpochView make_epoch_view(const engine::EpisodeLog& episode, int agents, double gamma) {
  if (agents < 1) throw std::invalid_argument("make_epoch_view: no agents");
  if (!(gamma > 0.0 && gamma <= 1.0)) throw std::invalid_argument("make_epoch_view: gamma outside (0, 1]");
  const auto& ds = episode.decisions;
  if (ds.empty()) throw std::invalid_argument("make_epoch_view: episode without decisions");
  if (ds.front().time != 0.0) throw std::invalid_argument("make_epoch_view: the first decision is not at time 0");
  EpochView v;
  v.agents = agents;
  v.agent_decisions.assign(static_cast<std::size_t>(agents), {});
  std::vector<int> current(static_cast<std::size_t>(agents), -1);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto& d = ds[i];
    if (d.agent < 0 || d.agent >= agents)
      throw std::invalid_argument("make_epoch_view: decision " + std::to_string(i) + " has agent " +
                                  std::to_string(d.agent));
    if (!std::isfinite(d.time) || (i > 0 && d.time < ds[i - 1].time))
      throw std::invalid_argument("make_epoch_view: decision times not sorted at decision " + std::to_string(i));
    const bool new_epoch = i == 0 || d.time > ds[i - 1].time;
    if (new_epoch && i > 0) v.last.insert(v.last.end(), current.begin(), current.end());
    if (new_epoch) v.time.push_back(d.time);
    auto& mine = v.agent_decisions[static_cast<std::size_t>(d.agent)];
    current[static_cast<std::size_t>(d.agent)] = static_cast<int>(mine.size());
    mine.push_back(static_cast<int>(i));
  }
  v.last.insert(v.last.end(), current.begin(), current.end());
  v.reward.assign(v.time.size(), 0.0);
  const double log_gamma = std::log(gamma);
  std::size_t e = 0;  // the epoch of the current reward: the last e with tau_e < t (0 if none)
  double previous = 0.0;
  for (std::size_t i = 0; i < episode.rewards.size(); ++i) {
    const auto& r = episode.rewards[i];
    if (!std::isfinite(r.time) || r.time < previous || !std::isfinite(r.value))
      throw std::invalid_argument("make_epoch_view: reward " + std::to_string(i) + " not finite or not sorted");
    previous = r.time;
    while (e + 1 < v.time.size() && v.time[e + 1] < r.time) ++e;
    v.reward[e] += std::exp(log_gamma * (r.time - v.time[e])) * r.value;
  }
  return v;
}

}  // namespace learning
