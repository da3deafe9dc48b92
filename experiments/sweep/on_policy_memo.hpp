#pragma once
// The on-policy values a sweep run has already computed, so that a controller two cells
// learned is simulated once per (seed, episode count). This happens often: iSEM selecting by
// eq. 1 usually keeps the slot that started from PoEM's first sample, and so returns PoEM's
// controller (90 of fig2b's 150 iSEM cells). The key is the controller itself, compared
// exactly; a 64-bit digest only skips the comparison for entries that cannot match. The memo
// keeps a bounded number of entries and bytes, the oldest dropped first: the cells that can
// share a controller (one rho, repetition, K and |Q_n|) are enumerated next to each other. A
// miss only computes the same numbers again, so no output depends on the memo or its bounds
// (tests/experiments/test_shared_runs.cpp).
//
// Thread-safe (ResultMemo): a second caller for a controller that is being evaluated waits for
// the first caller's result.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include "experiments/controller_fingerprint.hpp"  // controller_digest: the bucket of a controller
#include "experiments/on_policy.hpp"
#include "experiments/sweep/result_memo.hpp"
#include "learning/controller.hpp"

namespace experiments {

// Key: the controller itself (compared bit for bit), the seed and the episode count.
struct OnPolicyKey {
  std::uint64_t digest = 0;  // controller_digest(controller)
  learning::JointController controller;
  std::uint64_t seed = 0;
  std::size_t episodes = 0;
  bool operator==(const OnPolicyKey& o) const;
};

class OnPolicyMemo {
 public:
  // max_entries 0 keeps nothing: every call computes. Each entry holds a copy of its controller.
  // `pool`: as for ResultMemo (waiting callers help it), or nullptr.
  OnPolicyMemo(std::size_t max_entries, std::size_t max_bytes, engine::ThreadPool* pool = nullptr)
      : memo_(max_entries, max_bytes, pool) {}

  // The value of `controller` evaluated with `seed` over `episodes` episodes: a kept one, or
  // compute() (whose exception reaches every caller waiting for it, and is not kept).
  OnPolicyResult get(const learning::JointController& controller, std::uint64_t seed, std::size_t episodes,
                     const std::function<OnPolicyResult()>& compute);

  std::size_t computed() const { return memo_.computed(); }  // calls that ran compute()
  std::size_t reused() const { return memo_.reused(); }      // calls answered from an entry
  std::size_t kept_bytes() const { return memo_.kept_bytes(); }

 private:
  ResultMemo<OnPolicyKey, OnPolicyResult> memo_;
};

// Exactly the same controllers (shapes, coefficients bit for bit, labels).
bool same_controller(const learning::JointController& a, const learning::JointController& b);

}  // namespace experiments
