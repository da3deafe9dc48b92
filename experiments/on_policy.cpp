#include "experiments/on_policy.hpp"

#include <vector>

#include "experiments/episode_runner.hpp"

namespace experiments {

OnPolicyResult evaluate_on_policy(const models::Scenario& scenario, const models::PolicyFactory& factory,
                                  std::uint64_t seed, std::size_t episodes, engine::ThreadPool& pool) {
  std::vector<double> returns(episodes), saved(episodes), lost(episodes);
  run_episodes(scenario, factory, seed, 0, episodes, pool, [&](std::size_t i, models::EpisodeResult& r) {
    returns[i] = r.summary.discounted_return;
    saved[i] = r.summary.saved;
    lost[i] = r.summary.lost;
  });
  return {summarize(returns), summarize(saved), summarize(lost)};
}

}  // namespace experiments
