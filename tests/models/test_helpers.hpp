#pragma once
// Shared by the models tests: scenario paths and a loader that caches each file.
#include <map>
#include <string>

#include "models/scenario.hpp"

namespace models_test {

inline std::string scenario_path(const std::string& name) {
  return std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/" + name + ".json";
}

inline const models::Scenario& scenario(const std::string& name) {
  static std::map<std::string, models::Scenario> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, models::load_scenario(scenario_path(name))).first;
  return it->second;
}

// One root seed for the stochastic tests, printed on failure by the tests that use it.
inline constexpr std::uint64_t kRootSeed = 20170924;

}  // namespace models_test
