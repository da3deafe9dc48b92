#include "models/policy.hpp"

#include <stdexcept>

namespace models {

engine::RandomStream episode_stream(std::uint64_t master_seed, std::uint64_t episode, StreamPurpose purpose,
                                    std::uint64_t index) {
  return engine::RandomStream(master_seed, {episode, static_cast<std::uint64_t>(purpose), index});
}

engine::RandomStream policy_stream(const EpisodeInfo& info, int robot, std::uint64_t tag) {
  return engine::RandomStream(info.master_seed, {info.episode, static_cast<std::uint64_t>(StreamPurpose::policy),
                                                 static_cast<std::uint64_t>(robot), tag});
}

int nth_valid(std::span<const bool> valid, int k) {
  for (std::size_t m = 0; m < valid.size(); ++m)
    if (valid[m] && k-- == 0) return static_cast<int>(m);
  throw std::out_of_range("nth_valid: fewer valid macro-actions than asked for");
}

int count_valid(std::span<const bool> valid) {
  int n = 0;
  for (bool b : valid) n += b ? 1 : 0;
  return n;
}

}  // namespace models
