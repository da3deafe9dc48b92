// The behaviour policy's choices follow the probabilities it reports: a chi-square test of the
// empirical frequencies, with a fixed seed, at decisions grouped by the expert's recommendation.
#include <map>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "models/observation.hpp"
#include "models/policies/behaviour_policy.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"

using namespace models;

TEST_CASE("behaviour choices pass a chi-square test against their reported probabilities", "[policies][chi2]") {
  const Scenario& s = models_test::scenario("sar");
  const Simulator sim(s);
  // Chi-square critical values at p = 0.001 for 1..8 degrees of freedom.
  const double critical[] = {10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12};
  for (double rho : {0.5, 0.85}) {
    BehaviourPolicy policy(s, rho);
    policy.begin_episode(EpisodeInfo{models_test::kRootSeed, 0, sim.robots()});
    // A UGV at victim site 2, empty-handed, nothing needing help there or reported elsewhere:
    // the expert patrols, so its recommendation moves on as its memory changes.
    Observation o;
    o.location = 2;
    o.second_location = 2;
    const int index = encode_observation(o, s.site_count());
    const int n_actions = sim.macro_action_count(0);
    const auto valid_storage = std::make_unique<bool[]>(static_cast<std::size_t>(n_actions));
    const std::span<bool> valid(valid_storage.get(), static_cast<std::size_t>(n_actions));
    sim.valid_macro_actions(0, index, valid);
    DecisionContext c;
    c.robot = 0;
    c.type_index = sim.type_index(0);
    c.type_name = sim.type_name(0);
    c.observation = index;
    c.valid = valid;
    std::map<int, std::vector<int>> counts;  // expert's choice -> counts per macro-action
    for (int i = 0; i < 60000; ++i) {
      const PolicyChoice choice = policy.decide(c);
      REQUIRE(valid[static_cast<std::size_t>(choice.macro_action)]);
      REQUIRE(choice.probability == policy.probability(choice.macro_action, policy.last_expert_choice(), valid));
      auto& row = counts[policy.last_expert_choice()];
      row.resize(static_cast<std::size_t>(n_actions), 0);
      ++row[static_cast<std::size_t>(choice.macro_action)];
    }
    int groups = 0;
    for (const auto& [expert, row] : counts) {
      int total = 0;
      for (int k : row) total += k;
      if (total < 2000) continue;
      double chi2 = 0.0, sum_p = 0.0;
      int cells = 0;
      for (int m = 0; m < n_actions; ++m) {
        const double p = policy.probability(m, expert, valid);
        if (!valid[static_cast<std::size_t>(m)]) {
          CHECK(row[static_cast<std::size_t>(m)] == 0);
          continue;
        }
        sum_p += p;
        const double expected = p * total;
        chi2 += (row[static_cast<std::size_t>(m)] - expected) * (row[static_cast<std::size_t>(m)] - expected) / expected;
        ++cells;
      }
      CAPTURE(rho, expert, total, chi2);
      CHECK(sum_p == Approx(1.0).epsilon(1e-12));
      REQUIRE(cells >= 2);
      CHECK(chi2 < critical[cells - 2]);
      ++groups;
    }
    CHECK(groups >= 2);  // the patrol moved on: several recommendations were tested
  }
}
