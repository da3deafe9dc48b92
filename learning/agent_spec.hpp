#pragma once
// What a dataset says of one agent (learning/DATASET_FORMAT.md, "agents"): its type, its
// observation and macro-action counts, and its initiation sets. Its own header, so that the
// memory estimates (memory_estimate.hpp) use it without including the dataset.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace learning {

// valid[o * actions + m] != 0: macro-action m is in the initiation set of observation o.
// Empty: the sets are not known (every macro-action counts as valid).
using ValidMask = std::vector<std::uint8_t>;

struct AgentSpec {
  AgentSpec() = default;
  AgentSpec(std::string type_name, int observation_count, int action_count, ValidMask valid_sets = {})
      : type(std::move(type_name)), observations(observation_count), actions(action_count), valid(std::move(valid_sets)) {}
  std::string type;      // agent type name, e.g. "uav"
  int observations = 1;  // |O_n|
  int actions = 1;       // |M_n|
  ValidMask valid;       // observations x actions, or empty
  bool has_valid_sets() const { return !valid.empty(); }
  friend bool operator==(const AgentSpec&, const AgentSpec&) = default;
};

}  // namespace learning
