#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"

using engine::RandomStream;

TEST_CASE("streams give pinned values for a fixed seed and path", "[random]") {
  // Pinned once from this implementation; a change here breaks every stored dataset.
  RandomStream s(42, {7, 3});
  const std::vector<std::uint64_t> first{s(), s(), s()};
  RandomStream again(42, {7, 3});
  CHECK(first == std::vector<std::uint64_t>{again(), again(), again()});
  CHECK(engine::derive_seed(42, std::vector<std::uint64_t>{7, 3}) == 7962000395114072382ULL);
  CHECK(first[0] == 14637162886668917579ULL);
}

TEST_CASE("a stream's values do not depend on draws from other streams", "[random]") {
  RandomStream a(5, {1, 2});
  std::vector<double> alone;
  for (int i = 0; i < 100; ++i) alone.push_back(a.uniform01());

  RandomStream b(5, {1, 2});
  RandomStream other(5, {1, 3});
  std::vector<double> interleaved;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < i % 5; ++j) other.normal(0.0, 1.0);
    interleaved.push_back(b.uniform01());
  }
  CHECK(alone == interleaved);
}

TEST_CASE("different paths give different streams", "[random]") {
  const std::vector<std::vector<std::uint64_t>> paths{{}, {0}, {1}, {0, 0}, {0, 1}, {1, 0}, {2, 3, 4}};
  std::vector<std::uint64_t> seeds;
  for (const auto& p : paths) seeds.push_back(engine::derive_seed(9, p));
  for (std::size_t i = 0; i < seeds.size(); ++i)
    for (std::size_t j = i + 1; j < seeds.size(); ++j) CHECK(seeds[i] != seeds[j]);
  CHECK(engine::derive_seed(9, paths[3]) != engine::derive_seed(10, paths[3]));
}

TEST_CASE("distributions have the right moments", "[random]") {
  RandomStream s(123, {});
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = s.uniform(2.0, 4.0);
    REQUIRE(u >= 2.0);
    REQUIRE(u < 4.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Mean 3, variance 1/3; 5 standard errors.
  CHECK(std::abs(mean - 3.0) < 5.0 * std::sqrt(1.0 / 3.0 / n));
  CHECK(std::abs(var - 1.0 / 3.0) < 0.01);

  std::vector<int> counts(4, 0);
  const std::vector<double> w{1.0, 0.0, 2.0, 1.0};
  for (int i = 0; i < n; ++i) ++counts[s.categorical(w)];
  CHECK(counts[1] == 0);
  for (int k : {0, 2, 3}) {
    const double p = w[k] / 4.0;
    CHECK(std::abs(counts[k] - n * p) < 5.0 * std::sqrt(n * p * (1 - p)));
  }

  std::vector<double> d(5);
  std::vector<double> mean_d(5, 0.0);
  for (int i = 0; i < 20000; ++i) {
    s.dirichlet(1.0, d);
    double total = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      REQUIRE(d[k] >= 0.0);
      total += d[k];
      mean_d[k] += d[k] / 20000.0;
    }
    REQUIRE(std::abs(total - 1.0) < 1e-12);
  }
  // Dirichlet(1,...,1) in 5 dimensions: mean 0.2, sd of a component sqrt(0.2*0.8/6).
  for (double m : mean_d) CHECK(std::abs(m - 0.2) < 5.0 * std::sqrt(0.2 * 0.8 / 6.0 / 20000.0));
}
