#include <catch2/catch.hpp>

#include "models/policies/behaviour_policy.hpp"
#include "models/policies/random_policy.hpp"
#include "models/simulator.hpp"
#include "models/trace.hpp"
#include "test_helpers.hpp"

using namespace models;

namespace {

std::string trace_text(Simulator& sim, Policy& policy, std::uint64_t seed, std::uint64_t k) {
  TraceRecorder trace;
  RunOptions o;
  o.observer = &trace;
  sim.run(seed, k, policy, o);
  return trace.text();
}

}  // namespace

TEST_CASE("the same seed gives byte-identical traces", "[models][determinism]") {
  for (const char* name : {"sar", "sar-obstacles"}) {
    const Scenario& s = models_test::scenario(name);
    Simulator a(s), b(s);
    BehaviourPolicy pa(s, 0.5), pb(s, 0.5);
    const std::string ta = trace_text(a, pa, 7, 3);
    const std::string tb = trace_text(b, pb, 7, 3);
    REQUIRE(ta.size() > 10000);
    REQUIRE(ta == tb);
    // A different seed gives a different episode.
    REQUIRE(trace_text(a, pa, 8, 3) != ta);
  }
}

TEST_CASE("episode k is the same whether it is run first or after others", "[models][determinism]") {
  const Scenario& s = models_test::scenario("sar-obstacles");
  Simulator fresh(s), used(s);
  RandomPolicy p1, p2;
  const EpisodeResult first = fresh.run(11, 5, p1);
  EpisodeResult out;
  for (std::uint64_t k : {9u, 0u, 5u, 2u}) used.run(11, k, p2, {}, out);
  used.run(11, 5, p2, {}, out);
  REQUIRE(out.log == first.log);
  REQUIRE(out.summary.discounted_return == first.summary.discounted_return);
  REQUIRE(out.summary.length == first.summary.length);
  // Also with the trace on (observing does not change the run).
  TraceRecorder trace;
  RunOptions o;
  o.observer = &trace;
  o.record_events = true;
  const EpisodeResult observed = used.run(11, 5, p2, o);
  REQUIRE(observed.log == first.log);
}
