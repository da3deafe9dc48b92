#include "engine/random_stream.hpp"

#include <stdexcept>

#include <boost/random/bernoulli_distribution.hpp>
#include <boost/random/gamma_distribution.hpp>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_01.hpp>
#include <boost/random/uniform_int_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>

namespace engine {

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
}  // namespace

std::uint64_t derive_seed(std::uint64_t master_seed, std::span<const std::uint64_t> path) {
  // Length is mixed in so that (a) and (a, 0) differ.
  std::uint64_t h = splitmix64(master_seed ^ 0x6A09E667F3BCC908ULL);
  for (std::uint64_t id : path) h = splitmix64(h ^ splitmix64(id));
  return splitmix64(h ^ static_cast<std::uint64_t>(path.size()));
}

RandomStream::RandomStream(std::uint64_t seed) : engine_(seed) {}

RandomStream::RandomStream(std::uint64_t master_seed, std::initializer_list<std::uint64_t> path)
    : engine_(derive_seed(master_seed, std::span<const std::uint64_t>(path.begin(), path.size()))) {}

RandomStream::RandomStream(std::uint64_t master_seed, std::span<const std::uint64_t> path)
    : engine_(derive_seed(master_seed, path)) {}

double RandomStream::uniform01() { return boost::random::uniform_01<double>()(engine_); }

double RandomStream::uniform(double lo, double hi) {
  return boost::random::uniform_real_distribution<double>(lo, hi)(engine_);
}

int RandomStream::uniform_int(int lo, int hi) {
  return boost::random::uniform_int_distribution<int>(lo, hi)(engine_);
}

bool RandomStream::bernoulli(double p) {
  if (p <= 0.0) return false;
  if (p >= 1.0) return true;
  return boost::random::bernoulli_distribution<double>(p)(engine_);
}

double RandomStream::normal(double mean, double stddev) {
  return boost::random::normal_distribution<double>(mean, stddev)(engine_);
}

double RandomStream::gamma(double shape) {
  return boost::random::gamma_distribution<double>(shape, 1.0)(engine_);
}

int RandomStream::categorical(std::span<const double> weights) {
  double total = 0.0;
  for (double w : weights) {
    if (!(w >= 0.0)) throw std::invalid_argument("RandomStream::categorical: negative or NaN weight");
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("RandomStream::categorical: all weights are zero");
  const double u = uniform01() * total;
  double acc = 0.0;
  int last_positive = -1;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] <= 0.0) continue;
    acc += weights[i];
    last_positive = static_cast<int>(i);
    if (u < acc) return last_positive;
  }
  return last_positive;  // rounding: u landed on the total
}

void RandomStream::dirichlet(double alpha, std::span<double> out) {
  double total = 0.0;
  for (double& x : out) {
    x = gamma(alpha);
    total += x;
  }
  if (!(total > 0.0)) {  // astronomically unlikely underflow: fall back to uniform
    for (double& x : out) x = 1.0 / static_cast<double>(out.size());
    return;
  }
  for (double& x : out) x /= total;
}

}  // namespace engine
