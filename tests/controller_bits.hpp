#pragma once
// Bit-for-bit equality of joint controllers, for the tests of determinism (thread counts,
// unchanged starts): every entry of mu, lambda0, delta and lambda, compared as bytes.
#include <cstddef>
#include <cstring>

#include "learning/controller.hpp"

namespace test_support {

inline bool same_bits(const learning::JointController& a, const learning::JointController& b) {
  if (a.agents.size() != b.agents.size()) return false;
  auto same = [](const auto& x, const auto& y) {
    return x.rows() == y.rows() && x.cols() == y.cols() &&
           std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
  };
  for (std::size_t n = 0; n < a.agents.size(); ++n)
    if (!same(a.agents[n].mu, b.agents[n].mu) || !same(a.agents[n].lambda0, b.agents[n].lambda0) ||
        !same(a.agents[n].delta, b.agents[n].delta) || !same(a.agents[n].lambda, b.agents[n].lambda))
      return false;
  return true;
}

}  // namespace test_support
