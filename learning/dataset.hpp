#pragma once
// A dataset: the episodes of one data-collection run and the header that says where they came
// from (learning/DATASET_FORMAT.md). Plain data; the file format (JSON Lines) lives in dataset.cpp.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/decision_log.hpp"
#include "engine/json_input.hpp"
#include "learning/agent_spec.hpp"
#include "learning/dataset_rule_error.hpp"

namespace learning {

// Version 2 adds each agent's valid macro-actions per observation (the initiation sets); files
// of version 1 still load and carry no sets.
inline constexpr int kDatasetFormatVersion = 2;
inline constexpr int kOldestDatasetFormatVersion = 1;

struct DatasetHeader {
  int format_version = kDatasetFormatVersion;
  std::string scenario_name;
  std::string scenario_hash;
  std::string behaviour_policy;  // e.g. "expert-random mixture"
  double rho = 0.0;              // expert share of the behaviour policy, in [0, 1]
  // Collected with a controller (`collect --controller`): its fingerprint (16 hex digits) and
  // the share E of uniformly random valid macro-actions mixed in. Empty and 0 otherwise; the
  // file has the keys behaviour.controller and behaviour.epsilon only when a controller was used.
  std::string behaviour_controller;
  double behaviour_epsilon = 0.0;
  std::uint64_t seed = 0;
  std::size_t episode_count = 0;  // written as episodes.size(); checked on load
  std::string program_version;
  double gamma = 1.0;             // discount per unit of time, in (0, 1]
  std::vector<AgentSpec> agents;
  friend bool operator==(const DatasetHeader&, const DatasetHeader&) = default;
};

struct Dataset {
  DatasetHeader header;
  std::vector<engine::EpisodeLog> episodes;
};

// Checks a header (sizes, ranges) and an episode against it; throws a DatasetRuleError (a
// std::invalid_argument) naming the field of the header or of the episode's record that breaks
// a rule, with the reason. The rules are listed in DATASET_FORMAT.md.
void validate_header(const DatasetHeader& header);
void validate_episode(const DatasetHeader& header, const engine::EpisodeLog& episode);

// Validates, writes a temporary "<path>.tmp.<pid>.<n>" (engine/io/atomic_file.hpp), and renames it
// to `path` when complete. header.episode_count is ignored: the file records episodes.size().
void save_dataset(const Dataset& dataset, const std::filesystem::path& path);

// Reads and validates the whole file; any problem throws engine::InputError naming the file,
// the line and the field (`file:line: path: ...`), and nothing is returned.
// With `expected_scenario_hash`, a header whose hash differs (or is empty) is rejected.
Dataset load_dataset(const std::filesystem::path& path,
                     const std::optional<std::string>& expected_scenario_hash = std::nullopt);

// The episodes [begin, end) of `dataset` with the same header (episode_count updated).
Dataset slice(const Dataset& dataset, std::size_t begin, std::size_t end);

}  // namespace learning
