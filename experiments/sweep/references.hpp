#pragma once
// The reference rows of a sweep: the on-policy values of the hand-coded expert and of the
// behaviour policy at each rho, computed once per sweep (on their own seed, with
// evaluation.reference_episodes episodes) and kept in the folder's references.json. The summary,
// the figures' reference lines, the claims "beats the expert" and the report read them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/thread_pool.hpp"
#include "experiments/statistics.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "models/scenario.hpp"

namespace experiments {

// On-policy values of the hand-coded expert and of the behaviour policy at each rho, and the
// behaviour policy's own value on D_test (its mean discounted return).
struct ReferenceRow {
  std::string policy;  // "expert" or "behaviour"
  double rho = 1.0;    // the behaviour policy's rho (1 for the expert)
  Statistic onpolicy_value;
  Statistic victims_saved;
  Statistic victims_lost;
};

// A reference row as written in references.json and summary.json.
nlohmann::json to_json(const ReferenceRow& row);

// The folder's references.json when it exists; else computed (taking any of `reusable`, the rows
// of another folder of the same experiment, instead of simulating it again) and written there.
std::vector<ReferenceRow> reference_rows(const SweepConfig& config, const models::Scenario& scenario,
                                         const std::vector<ReferenceRow>& reusable, engine::ThreadPool& pool);

// The folder's own references.json, which must hold exactly the rows of `config` (the expert
// and one behaviour row per grid.rho): a damaged file (e.g. []) is an InputError, never a
// figure without its reference lines.
std::vector<ReferenceRow> read_references_file(const std::string& file, const SweepConfig& config);

// Reads references.json strictly; throws engine::InputError naming the file, the line of the
// entry and the missing or bad key.
std::vector<ReferenceRow> read_references_file(const std::string& file);

}  // namespace experiments
