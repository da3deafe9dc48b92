#pragma once
// The seeds of a sweep: one stream per (repetition, purpose), derived from the config's seed
// (engine::derive_seed), so that no two purposes share a stream and a repetition's data do not
// depend on which cells run.
#include <cstdint>

#include "experiments/sweep/sweep_config.hpp"

namespace experiments {

// Streams of a repetition, by purpose; the same for every cell of the repetition, so PoEM and
// iSEM (and every K, M, Q) of a repetition see the same data and the same first sample.
// `rollouts` (iSEM's selection by simulated returns) and `simulation` (mcem's collection and
// validation episodes) are disjoint from every other use.
enum class SeedPurpose : std::uint64_t {
  train = 1, eval = 2, test = 3, onpolicy = 4, learning = 5, reference = 6, rollouts = 7,
  simulation = 8  // a simulating learner's own episodes (mcem)
};
std::uint64_t seed_for(const SweepConfig& c, int repetition, SeedPurpose purpose);

}  // namespace experiments
