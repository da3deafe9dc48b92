#pragma once
// Data collection: K episodes of a scenario under a built-in policy (the behaviour policy for
// learning), as a learning::Dataset with its header. The bytes of a saved dataset do not
// depend on the number of threads.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/thread_pool.hpp"
#include "learning/dataset.hpp"
#include "models/policy.hpp"
#include "models/scenario.hpp"

namespace experiments {

// A stable identity of a scenario: FNV-1a 64 of its canonical JSON (keys sorted, no
// whitespace), in hex. Two files with the same content in another layout share it.
std::string scenario_hash(const std::string& scenario_path);

// Refuses a scenario whose episodes end before any decision (victims.count 0): there is
// nothing to simulate or record. simulate and collect both check it before running.
// Also refuses a scenario in which no robot can carry a victim (no victim could ever be saved).
void require_victims(const models::Scenario& scenario);
// Refuses (std::runtime_error naming `what`, the path and both hashes) a scenario whose content
// hash is not the dataset's: rollouts on another scenario would score the slots of a controller
// learned from other data.
void require_scenario_of_data(const std::string& scenario_path, const std::string& what, const std::string& data_hash,
                              const std::string& data_file);
// What is legal but probably a mistake, one line each naming the field: robots that can never
// communicate (no range between any pair, or success_probability 0). Printed on stderr by
// simulate, collect and sweep (a warning, not an error: a scenario without communication is a
// valid experiment).
std::vector<std::string> scenario_warnings(const models::Scenario& scenario);

struct CollectionRequest {
  std::string scenario_path;
  std::string policy = "behaviour";  // random | expert | behaviour
  double rho = 0.85;                 // behaviour policy only
  std::uint64_t seed = 0;
  std::size_t episodes = 0;
  std::size_t first_episode = 0;     // episode indices first .. first + episodes - 1
};

// Loads the scenario, runs the episodes on `pool` and returns the dataset. `progress` gets
// the number of finished episodes.
learning::Dataset collect_dataset(const CollectionRequest& request, engine::ThreadPool& pool,
                                  const std::function<void(std::size_t)>& progress = {});
// Same with an already loaded scenario and its hash.
learning::Dataset collect_dataset(const models::Scenario& scenario, const std::string& hash,
                                  const CollectionRequest& request, engine::ThreadPool& pool,
                                  const std::function<void(std::size_t)>& progress = {});
// Same with any policy (e.g. learned controllers); request.policy only labels the header.
learning::Dataset collect_dataset(const models::Scenario& scenario, const std::string& hash,
                                  const models::PolicyFactory& factory, const CollectionRequest& request,
                                  engine::ThreadPool& pool, const std::function<void(std::size_t)>& progress = {});

}  // namespace experiments
