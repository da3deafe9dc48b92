#pragma once
// The algorithms of a sweep: pairs (learner, selection) whose names come from the learner
// registry (learning/learner_registry.hpp) and, for the selections, from the estimators' list.
// A learner without selections is one algorithm named after it ("poem", "frequency", "awr");
// a learner with selections (iSEM) is one algorithm per selection: its first selection under
// the learner's own name ("isem": eq. 1) and the others as "isem-wis", "isem-rollouts", ...
//
// The table's order sorts records: first every learner's own algorithm in registration order,
// then the selection variants. Appending a learner to the registry therefore keeps the records of
// existing sweeps in their order.
#include <compare>
#include <optional>
#include <string>
#include <vector>

#include "learning/learner.hpp"

namespace experiments {

struct Algorithm {
  int id = 0;  // index into sweep_algorithms()
  friend auto operator<=>(const Algorithm&, const Algorithm&) = default;
};

struct AlgorithmInfo {
  std::string name;                            // "isem-wis"
  const learning::Learner* learner = nullptr;  // from the registry
  std::string selection;                       // "wis"; "" for learners without selections
};

const std::vector<AlgorithmInfo>& sweep_algorithms();
const AlgorithmInfo& info(Algorithm a);
const learning::Learner& learner_of(Algorithm a);

const char* algorithm_name(Algorithm a);
// By its name in a record ("isem" is iSEM selecting by eq. 1); nullopt when unknown.
std::optional<Algorithm> parse_algorithm(const std::string& name);
// The named algorithm; throws std::logic_error when the registry has none (a programming error).
Algorithm algorithm_named(const std::string& name);
// The algorithm of `learner` selecting by `selection`.
std::optional<Algorithm> algorithm_of(const learning::Learner& learner, const std::string& selection);
// Every name a config may list: the table's names, plus "LEARNER-SELECTION" for each learner's
// first selection (e.g. "isem-eq1").
std::vector<std::string> config_algorithm_names();

// Learners with slots (M, a grid axis): iSEM.
bool is_isem(Algorithm a);
// What the algorithm selects by ("" for learners without selections).
const char* selection_name(Algorithm a);
// Learners with controller nodes (Q, a grid axis): PoEM, iSEM, mcem; not the batch baselines.
bool has_nodes(Algorithm a);
// The label of tables and figures, e.g. "iSEM (select by WIS)", "awr (beyond the paper)".
std::string learner_label(Algorithm a);

}  // namespace experiments
