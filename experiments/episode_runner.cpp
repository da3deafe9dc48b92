#include "experiments/episode_runner.hpp"

#include <algorithm>
#include <atomic>

namespace experiments {

void run_episodes(const models::Scenario& scenario, const models::PolicyFactory& factory, std::uint64_t seed,
                  std::size_t first, std::size_t count, engine::ThreadPool& pool, const EpisodeVisitor& visit,
                  const std::function<void(std::size_t)>& progress) {
  if (count == 0) return;
  // Chunks amortize the simulator's set-up; several per thread balance the load.
  const std::size_t chunks = std::min<std::size_t>(count, std::max<std::size_t>(1, pool.size() * 8));
  const std::size_t per_chunk = (count + chunks - 1) / chunks;
  std::atomic<std::size_t> finished{0};
  pool.parallel_for(chunks, [&](std::size_t c) {
    const std::size_t begin = c * per_chunk, end = std::min(count, begin + per_chunk);
    if (begin >= end) return;
    models::Simulator simulator(scenario);
    models::EpisodeResult result;
    for (std::size_t i = begin; i < end; ++i) {
      const auto policy = factory();
      simulator.run(seed, first + i, *policy, {}, result);
      visit(i, result);
      const std::size_t done = finished.fetch_add(1) + 1;
      if (progress) progress(done);
    }
  });
}

}  // namespace experiments
