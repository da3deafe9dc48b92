#pragma once
// Wall-clock seconds taken by a callable, for the benchmark programs only (timings never
// belong in tests).
#include <chrono>

namespace bench {

template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace bench
