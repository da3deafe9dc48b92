#pragma once
// A tiny sweep of the real SAR scenario shared by the sweep tests, and its records without
// timings (the part that must reproduce exactly).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/sweep/records.hpp"

namespace sweep_fixtures {

inline nlohmann::json tiny_config(const std::filesystem::path& out, const std::string& name = "tiny") {
  nlohmann::json j = nlohmann::json::parse(R"({
    "grid": {"rho": [0.85], "K": [10, 20], "M": [2], "Q": [1, 2]},
    "algorithms": ["poem", "isem"], "repetitions": 2, "seed": 11,
    "poem": {"max_iterations": 40},
    "isem": {"epsilon": 0.05, "t_max": 2},
    "evaluation": {"eval_min": 10, "test_episodes": 30, "onpolicy_episodes": 30, "reference_episodes": 30},
    "figures": [{"name": "k", "x": "K", "where": {"Q": 2}}]
  })");
  j["name"] = name;
  j["scenario"] = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  j["output_dir"] = out.string();
  return j;
}

inline std::vector<nlohmann::json> records_without_timings(const std::filesystem::path& dir) {
  experiments::RecordStore store((dir / "records.jsonl").string());
  store.load();
  std::vector<nlohmann::json> out;
  for (const auto& [key, r] : store.records()) out.push_back(experiments::to_json(r, false));
  return out;
}

}  // namespace sweep_fixtures
