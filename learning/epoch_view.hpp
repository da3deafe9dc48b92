#pragma once
// The joint-epoch view of an episode (docs/learning.md, "Data"). Decisions at the same time form an
// epoch e at time tau_e (tau_0 = 0). R_e = the rewards in (tau_e, tau_{e+1}] (the last epoch:
// everything after tau_{E-1}; a reward at time 0 goes to epoch 0), each discounted to tau_e by
// gamma^(t - tau_e). Tie rule: a reward at the same instant as a decision belongs to the epoch
// before that decision. j_n(e) = the index of agent n's last decision at or before epoch e,
// counted among agent n's own decisions (-1 while agent n has not decided yet).
#include <cstddef>
#include <vector>

#include "engine/decision_log.hpp"

namespace learning {

struct EpochView {
  int agents = 0;
  std::vector<double> time;    // tau_e
  std::vector<double> reward;  // R_e, discounted to tau_e
  std::vector<int> last;       // epochs x agents, row-major: j_n(e)
  // Per agent, the indices into EpisodeLog::decisions of its decisions, in order.
  std::vector<std::vector<int>> agent_decisions;

  std::size_t epochs() const { return time.size(); }
  int last_decision(std::size_t e, int n) const { return last[e * static_cast<std::size_t>(agents) + static_cast<std::size_t>(n)]; }
  // sum_e gamma^(tau_e) R_e: the discounted return of the episode.
  double value(double gamma) const;
};

// Requires decisions sorted by time with the first at time 0, agents in [0, agents), rewards
// sorted by time at times >= 0, gamma in (0, 1]; throws std::invalid_argument otherwise.
EpochView make_epoch_view(const engine::EpisodeLog& episode, int agents, double gamma);

}  // namespace learning
