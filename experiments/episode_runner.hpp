#pragma once
// Runs many episodes of one scenario in parallel. Episode k depends only on (scenario, seed, k,
// policy), so the results are identical whatever the pool size or the chunking; `visit` is
// called from worker threads and must write by index.
#include <cstddef>
#include <cstdint>
#include <functional>

#include "engine/thread_pool.hpp"
#include "models/policy.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"

namespace experiments {

using EpisodeVisitor = std::function<void(std::size_t k, models::EpisodeResult& result)>;

// Episodes first .. first + count - 1, each with a fresh policy from `factory`. `progress`
// (optional) is called with the number of episodes finished so far, from any thread.
void run_episodes(const models::Scenario& scenario, const models::PolicyFactory& factory, std::uint64_t seed,
                  std::size_t first, std::size_t count, engine::ThreadPool& pool, const EpisodeVisitor& visit,
                  const std::function<void(std::size_t)>& progress = {});

}  // namespace experiments
