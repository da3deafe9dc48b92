#pragma once
// What the cells of one sweep run share besides their data (README, "Work that would be done
// twice is not"): the on-policy evaluation of a controller that several cells learned, and the
// first PoEM run of a (rho, repetition, K, |Q_n|). No output depends on them, only the time.
#include <cstddef>
#include <cstdint>

#include "engine/thread_pool.hpp"
#include "experiments/sweep/grid_axes.hpp"
#include "experiments/sweep/on_policy_memo.hpp"
#include "experiments/sweep/result_memo.hpp"
#include "learning/poem.hpp"

namespace experiments {

// What is kept of each kind of shared result by default (SharedRuns): the cells that can share
// one are enumerated next to each other, so a few dozen entries suffice; the byte bound keeps
// large controllers (an entry holds one: 3.5 MB for the SAR team at |Q_n| = 10) in check.
inline constexpr std::size_t kSharedRunEntries = 64;
inline constexpr std::size_t kSharedRunBytes = std::size_t{256} << 20;

// The first PoEM run of a (rho, repetition, K, |Q_n|, PoEM's axes): slot 0 of iSEM's iteration 1
// starts from the same sample in PoEM and in every iSEM cell of it. `axes` are the extra axes
// that apply to PoEM (its own fields and the evaluation's): an iSEM-only axis shares the run.
struct FirstRunKey {
  std::uint64_t digest = 0;  // of the rest
  double rho = 0.0;
  int repetition = 0, K = 0, Q = 0;
  AxisValues axes;
  FirstRunKey(double rho, int repetition, int K, int Q, AxisValues axes = {});
  bool operator==(const FirstRunKey&) const = default;
};

// What the cells of one sweep run share besides their data: the on-policy evaluation of a
// controller that another cell learned too, and the first PoEM run. No output depends on them,
// only the time (tests/experiments/test_shared_runs.cpp).
// Each kind keeps at most `max_entries` entries and `max_bytes` bytes (SweepOptions).
// A cell waiting for an entry another cell computes helps `pool` meanwhile.
struct SharedRuns {
  SharedRuns(std::size_t max_entries, std::size_t max_bytes, engine::ThreadPool& pool)
      : onpolicy(max_entries, max_bytes, &pool), first_run(max_entries, max_bytes, &pool) {}
  OnPolicyMemo onpolicy;
  ResultMemo<FirstRunKey, learning::PoemResult> first_run;
};

}  // namespace experiments
