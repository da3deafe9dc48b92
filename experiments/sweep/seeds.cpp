#include "experiments/sweep/seeds.hpp"

#include "engine/random_stream.hpp"

namespace experiments {

std::uint64_t seed_for(const SweepConfig& c, int repetition, SeedPurpose purpose) {
  const std::uint64_t path[] = {static_cast<std::uint64_t>(repetition), static_cast<std::uint64_t>(purpose)};
  return engine::derive_seed(c.seed, path);
}

}  // namespace experiments
