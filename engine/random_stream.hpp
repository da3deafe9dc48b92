#pragma once
// Reproducible random streams. A stream is derived from (master seed, path of ids), e.g.
// (seed, episode, robot, purpose), so every entity draws from its own stream and its values
// do not depend on what other streams do. Distributions are Boost.Random's, whose output is
// fixed by their implementation (unlike std:: distributions, which differ between libraries).
// What it implements is defined in docs/sar-domain.md ("Determinism") and docs/learners.md
// ("Seeds").
#include <cstdint>
#include <initializer_list>
#include <span>
#include <vector>

#include <boost/random/mersenne_twister.hpp>

namespace engine {

// Mixes a path of ids into one 64-bit seed (SplitMix64 finalizer chained over the path).
std::uint64_t derive_seed(std::uint64_t master_seed, std::span<const std::uint64_t> path);

class RandomStream {
 public:
  using result_type = std::uint64_t;

  explicit RandomStream(std::uint64_t seed = 0);
  RandomStream(std::uint64_t master_seed, std::initializer_list<std::uint64_t> path);
  RandomStream(std::uint64_t master_seed, std::span<const std::uint64_t> path);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return engine_(); }

  double uniform01();                        // [0, 1)
  double uniform(double lo, double hi);      // [lo, hi)
  int uniform_int(int lo, int hi);           // inclusive [lo, hi]
  bool bernoulli(double p);
  double normal(double mean, double stddev);
  double gamma(double shape);                // scale 1
  // Index drawn with probability proportional to weights (non-negative, not all zero).
  int categorical(std::span<const double> weights);
  // Fills `out` with a Dirichlet(alpha, ..., alpha) sample.
  void dirichlet(double alpha, std::span<double> out);

 private:
  boost::random::mt19937_64 engine_;
};

}  // namespace engine
