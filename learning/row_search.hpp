#pragma once
// `rowsearch`: improvement of a reactive (|Q| = 1) controller by single-row changes scored with
// the simulator on common random numbers (docs/learning.md, "rowsearch"; beyond the paper: the
// common-random-number policy search of PEGASUS, Ng and Jordan, UAI 2000, applied as coordinate
// ascent over the rows of the controller). Not batch: it needs an EpisodeSource.
//
// A row is one agent's choice at one observation (lambda(o, .)), or at its first decision
// (lambda0). From theta_0 = the init (projected onto the valid sets), round r = 0 .. T-1:
//   1. N screening episodes of theta_r (E = 0) on the round's screening seeds: their returns, and
//      how often each row decided;
//   2. the R rows that decided most (ties: lower agent, then the first decision, then lower
//      observation); for each, every valid macro-action other than the row's choice (its largest
//      entry, lowest index on ties) as a deterministic row: its N episodes on the same seeds, and
//      the paired gain d_k = G_k(candidate) - G_k(theta_r) with its t = mean(d) / (sd(d) / sqrt N);
//   3. a candidate passes when t >= min_t and mean(d) > 0; per row the best passes;
//   4. the passing changes, largest gain first, at most max_changes: each is added to the
//      controller of the accepted ones when its V validation episodes (fresh seeds of the round,
//      common to every trial) beat that controller's on the same seeds.
// The search stops after T rounds, or at a round that accepts nothing. Seeds: round r's screening
// (seed, {r, 1}) and validation (seed, {r, 2}) master seeds; the caller keeps `seed` disjoint
// from every other use. Thread-count invariant: the source's runs are.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/episode_source.hpp"
#include "learning/valid_sets.hpp"

namespace learning {

struct RowSearchSettings {
  int rounds = 4;                            // T
  int rows = 16;                             // R: rows screened per round
  std::size_t screen_episodes = 300;         // N, on common seeds
  std::size_t validation_episodes = 1000;    // V, on fresh common seeds
  int max_changes = 4;                       // changes tried together per round
  double min_t = 2.0;                        // the screening's paired-t threshold
};

// Throws std::invalid_argument naming the field.
void validate(const RowSearchSettings& settings);

// One row's change: agent n's choice at observation o (o = kFirstDecision: its lambda0 row).
struct RowChange {
  static constexpr int kFirstDecision = -1;
  int agent = 0;
  int observation = 0;
  int action = 0;
  double gain = 0.0;  // the screening's mean paired gain
  double t = 0.0;     // and its paired t
};

struct RowSearchRound {
  int round = 0;
  std::size_t simulated_episodes = 0;  // so far, this round included
  double screen_value = 0.0;           // theta_r's mean return on the screening seeds
  int candidates = 0;                  // changes screened
  int passed = 0;                      // changes past the screening's threshold (one per row)
  double validation_before = 0.0;      // theta_r on the validation seeds
  double validation_after = 0.0;       // theta_{r+1} on the same seeds
  std::vector<RowChange> accepted;
};

struct RowSearchResult {
  JointController start;       // theta_0: the init projected onto the valid sets
  JointController controller;  // the last round's
  std::vector<RowSearchRound> rounds;
  std::size_t simulated_episodes = 0;
};

struct RowSearchSeeds {
  std::uint64_t screening = 0;
  std::uint64_t validation = 0;
};
RowSearchSeeds row_search_seeds(std::uint64_t seed, int round);

// `init` must be reactive (one node per agent). `restrictions`: one per agent (e.g.
// action_restrictions(D_train)); empty: every entry valid. Throws std::invalid_argument.
RowSearchResult run_row_search(const JointController& init, std::span<const ActionRestriction> restrictions,
                               const EpisodeSource& source, const RowSearchSettings& settings, std::uint64_t seed,
                               engine::ThreadPool& pool,
                               const std::function<void(const RowSearchRound&)>& on_round = {});

// The episodes' discounted returns in order (the dataset header's gamma).
std::vector<double> episode_returns(const Dataset& dataset);

}  // namespace learning
