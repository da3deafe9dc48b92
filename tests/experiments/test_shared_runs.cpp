// The results a sweep's cells share (SharedRuns): the on-policy memo's exact keys (controller
// bit for bit, seed, episode count), its bound and thread safety, and that neither it nor the
// shared first PoEM run changes any output of a sweep.
#include <atomic>
#include <filesystem>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "engine/thread_pool.hpp"
#include "experiments/sweep/on_policy_memo.hpp"
#include "learning/memory_estimate.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "sweep_fixtures.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kUnbounded = std::size_t{1} << 40;

learning::JointController two_agents() {
  learning::JointController c;
  c.agents.emplace_back(learning::ControllerShape{2, 3, 4});
  c.agents.emplace_back(learning::ControllerShape{1, 2, 2});
  c.agents[0].delta_at(1, 2, 0) = 0.25;
  c.agents[0].delta_at(1, 2, 1) = 0.75;
  return c;
}

OnPolicyResult result_with(double value) {
  OnPolicyResult r;
  r.discounted_return.mean = value;
  r.discounted_return.n = 1;
  return r;
}

}  // namespace

TEST_CASE("the memo answers the same controller, seed and count once, and anything else afresh", "[memo]") {
  OnPolicyMemo memo(8, kUnbounded);
  int calls = 0;
  const auto compute = [&calls](double v) {
    return [&calls, v] {
      ++calls;
      return result_with(v);
    };
  };
  const learning::JointController a = two_agents();
  CHECK(memo.get(a, 7, 100, compute(1.0)).discounted_return.mean == 1.0);
  // An equal copy is answered from the entry (its compute would give another value).
  const learning::JointController a_copy = a;
  CHECK(memo.get(a_copy, 7, 100, compute(2.0)).discounted_return.mean == 1.0);
  CHECK(calls == 1);
  // One coefficient one ulp away, another seed, another count, another label: all computed.
  learning::JointController b = a;
  b.agents[1].lambda(0, 1) = std::nextafter(b.agents[1].lambda(0, 1), 1.0);
  CHECK(memo.get(b, 7, 100, compute(3.0)).discounted_return.mean == 3.0);
  CHECK(memo.get(a, 8, 100, compute(4.0)).discounted_return.mean == 4.0);
  CHECK(memo.get(a, 7, 101, compute(5.0)).discounted_return.mean == 5.0);
  learning::JointController labelled = a;
  labelled.agent_types = {"ugv", "uav"};
  CHECK(memo.get(labelled, 7, 100, compute(6.0)).discounted_return.mean == 6.0);
  // -0.0 and 0.0 are different bits, so different keys (the memo never guesses).
  learning::JointController negative_zero = a;
  negative_zero.agents[0].delta_at(0, 0, 0) = 0.0;
  learning::JointController signed_zero = negative_zero;
  signed_zero.agents[0].delta_at(0, 0, 0) = -0.0;
  CHECK_FALSE(same_controller(negative_zero, signed_zero));
  CHECK(calls == 5);
  CHECK(memo.computed() == 5);
  CHECK(memo.reused() == 1);
  CHECK(controller_digest(a) == controller_digest(a_copy));
  CHECK(controller_digest(a) != controller_digest(b));
}

TEST_CASE("the memo keeps at most its capacity, oldest out first; capacity 0 keeps nothing", "[memo]") {
  int calls = 0;
  const auto compute = [&calls] {
    ++calls;
    return result_with(calls);
  };
  learning::JointController a = two_agents(), b = two_agents();
  b.agents[0].mu(0) = 0.25;
  b.agents[0].mu(1) = 0.75;
  OnPolicyMemo one(1, kUnbounded);
  one.get(a, 1, 10, compute);
  one.get(b, 1, 10, compute);  // drops a
  one.get(a, 1, 10, compute);  // computed again
  one.get(a, 1, 10, compute);  // kept
  CHECK(calls == 3);
  CHECK(one.reused() == 1);
  OnPolicyMemo none(0, kUnbounded);
  none.get(a, 1, 10, compute);
  none.get(a, 1, 10, compute);
  CHECK(calls == 5);
  CHECK(none.reused() == 0);
}

TEST_CASE("the memo keeps at most its bytes, though always the newest entry", "[memo]") {
  const learning::JointController a = two_agents();
  // Agent 0: |Q| 2, 3 observations, 4 actions; agent 1: |Q| 1, 2 observations, 2 actions.
  const std::size_t bytes = sizeof(double) * ((2 + 2 * 4 + 3 * 2 * 2 + 3 * 2 * 4) + (1 + 1 * 2 + 2 * 1 * 1 + 2 * 1 * 2));
  CHECK(learning::controller_bytes(a) == bytes);
  learning::JointController b = a;
  b.agents[0].mu(0) = 0.25;
  b.agents[0].mu(1) = 0.75;
  int calls = 0;
  const auto compute = [&calls] {
    ++calls;
    return result_with(calls);
  };
  OnPolicyMemo two(8, 2 * bytes);  // room for two
  two.get(a, 1, 10, compute);
  two.get(b, 1, 10, compute);
  CHECK(two.kept_bytes() == 2 * bytes);
  two.get(a, 2, 10, compute);  // drops (a, 1)
  CHECK(two.kept_bytes() == 2 * bytes);
  two.get(b, 1, 10, compute);  // kept
  two.get(a, 1, 10, compute);  // computed again
  CHECK(calls == 4);
  OnPolicyMemo tiny(8, 1);  // smaller than any entry: the newest is still kept
  tiny.get(a, 1, 10, compute);
  tiny.get(a, 1, 10, compute);
  CHECK(calls == 5);
  CHECK(tiny.kept_bytes() == bytes);
}

TEST_CASE("a failed evaluation reaches its caller and is not kept", "[memo]") {
  OnPolicyMemo memo(4, kUnbounded);
  const learning::JointController a = two_agents();
  CHECK_THROWS_AS(memo.get(a, 1, 10, []() -> OnPolicyResult { throw std::runtime_error("simulator failed"); }),
                  std::runtime_error);
  CHECK(memo.get(a, 1, 10, [] { return result_with(9.0); }).discounted_return.mean == 9.0);
}

TEST_CASE("concurrent callers with the same controller share one evaluation", "[memo]") {
  OnPolicyMemo memo(4, kUnbounded);
  const learning::JointController a = two_agents();
  std::atomic<int> calls{0};
  engine::ThreadPool pool(4);
  std::vector<double> got(16);
  pool.parallel_for(got.size(), [&](std::size_t i) {
    got[i] = memo.get(a, 3, 50, [&] {
                   ++calls;
                   // Nested work on the same pool while others may wait for this entry.
                   std::vector<double> part(8);
                   pool.parallel_for(part.size(), [&](std::size_t k) { part[k] = static_cast<double>(k); });
                   return result_with(part[7]);
                 }).discounted_return.mean;
  });
  CHECK(calls.load() == 1);
  for (double v : got) CHECK(v == 7.0);
  CHECK(memo.reused() == got.size() - 1);
}

TEST_CASE("a sweep writes the same records with and without shared runs", "[memo][sweep]") {
  const auto with_memo = test_support::temp_path("memo_on"), without = test_support::temp_path("memo_off");
  fs::remove_all(with_memo);
  fs::remove_all(without);
  SweepOptions options;
  options.threads = 2;
  options.figures = false;
  const SweepOutcome on = run_sweep(parse_sweep_config(sweep_fixtures::tiny_config(with_memo), "tiny.json"), options);
  options.shared_runs = 0;
  const SweepOutcome off = run_sweep(parse_sweep_config(sweep_fixtures::tiny_config(without), "tiny.json"), options);
  REQUIRE(on.complete);
  REQUIRE(off.complete);
  CHECK(sweep_fixtures::records_without_timings(with_memo) == sweep_fixtures::records_without_timings(without));
  // The tiny sweep has iSEM cells that return PoEM's controller (eq. 1 cannot tell the slots
  // apart at K = 10 and 20, so slot 0, started from PoEM's sample, is kept): the memo is used.
  CHECK(on.onpolicy_reused > 0);
  CHECK(off.onpolicy_reused == 0);
  // PoEM and iSEM (M = 2) of each (repetition, K, |Q_n|) start slot 0 from the same sample:
  // one run each for 2 x 2 x 2 of them, the other cell takes it.
  CHECK(on.first_runs_reused == 8);
  CHECK(off.first_runs_reused == 0);
}
