// The learner registry as the sweep and the command line see it: algorithm names and their
// order, learner sections in a sweep config, the cells of each kind of learner, and a tiny sweep
// with the learners beyond the paper (simulated episodes, learning curves, the seeds mcem uses).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sar_episode_source.hpp"
#include "experiments/sweep/algorithms.hpp"
#include "experiments/sweep/cell_runner.hpp"
#include "experiments/sweep/data_cache.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/learner_registry.hpp"
#include "learning/mcem.hpp"
#include "learning/valid_sets.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json base_config(const fs::path& out) {
  json j = json::parse(R"({
    "name": "registry", "grid": {"rho": [0.85], "K": [30], "M": [2], "Q": [1, 2]},
    "algorithms": ["poem", "frequency", "awr", "mcem", "isem-rollouts"], "repetitions": 2, "seed": 5,
    "isem": {"t_max": 2, "rollout_episodes": 10},
    "mcem": {"iterations": 3, "episodes_per_iteration": 12, "validation_episodes": 8},
    "evaluation": {"eval_min": 10, "test_episodes": 20, "onpolicy_episodes": 25, "reference_episodes": 10},
    "figures": [{"name": "q", "x": "Q"}]
  })");
  j["scenario"] = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  j["output_dir"] = out.string();
  return j;
}

std::string error_of(const json& j) {
  try {
    parse_sweep_config(j, "cfg.json");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("sweep algorithms come from the registry, in an order that keeps old records sorted", "[registry]") {
  std::set<std::string> names;
  for (const learning::Learner* l : learning::learners()) {
    CHECK(names.insert(l->name()).second);
    for (const auto& f : l->fields()) {
      const auto sections = l->sections();
      CHECK(std::find(sections.begin(), sections.end(), f.section) != sections.end());
    }
  }
  // The seven algorithms of the enum the registry replaced keep their relative order (it sorts
  // records), and the learners beyond the paper come after the baseline.
  const char* old_order[] = {"poem", "isem", "frequency", "isem-wis", "isem-wpdis", "isem-clipped", "isem-rollouts"};
  for (std::size_t i = 1; i < std::size(old_order); ++i)
    CHECK(algorithm_named(old_order[i - 1]) < algorithm_named(old_order[i]));
  CHECK(algorithm_named("frequency") < algorithm_named("awr"));
  CHECK(algorithm_named("awr") < algorithm_named("mcem"));
  CHECK(std::string(selection_name(algorithm_named("isem-rollouts"))) == "rollouts");
  CHECK(learner_label(algorithm_named("mcem")) == "Monte-Carlo EM (beyond the paper, simulates)");
  CHECK(learner_label(algorithm_named("awr")) == "advantage-weighted cloning (beyond the paper)");
  CHECK(learner_label(algorithm_named("isem-wis")) == "iSEM (select by WIS)");
  CHECK_FALSE(parse_algorithm("isem-eq1"));  // a config name only, never a record's
  const auto config_names = config_algorithm_names();
  CHECK(std::find(config_names.begin(), config_names.end(), "isem-eq1") != config_names.end());
}

TEST_CASE("a sweep config's learner sections are parsed once into typed settings", "[registry]") {
  const auto dir = test_support::temp_path("registry_parse");
  json j = base_config(dir);
  j["awr"] = {{"beta", 2.5}, {"greedy", false}};
  const SweepConfig c = parse_sweep_config(j, "cfg.json");
  const auto awr = learning::parse_learner_settings(*learning::find_learner("awr"), json{{"awr", j["awr"]}},
                                                    engine::JsonSource{"x"});
  CHECK(c.settings_of(*learning::find_learner("awr")).to_json() == awr->to_json());
  CHECK(c.settings_of(*learning::find_learner("awr")).to_json()["awr"]["beta"] == 2.5);
  CHECK(c.settings_of(*learning::find_learner("mcem")).to_json()["mcem"]["iterations"] == 3);

  json bad = base_config(dir);
  bad["mcem"]["bogus"] = 1;
  CHECK_THAT(error_of(bad), Catch::StartsWith("cfg.json: mcem.bogus: unknown key (known keys: \"init\""));
  bad = base_config(dir);
  bad["mcem"]["init"] = "no-such-controller.json";
  CHECK_THAT(error_of(bad), Catch::StartsWith("cfg.json: mcem.init: expected \"frequency\", \"awr\" or a controller file"));
  bad = base_config(dir);
  bad["awr"] = {{"beta", 0}};
  CHECK_THAT(error_of(bad), Catch::StartsWith("cfg.json: awr.beta: expected a number in (0, inf]"));
  bad = base_config(dir);
  bad["algorithms"] = json::array({"poem", "nope"});
  CHECK_THAT(error_of(bad), Catch::Contains("algorithms[1]: expected one of \"poem\", \"isem\", \"isem-eq1\""));
  bad = base_config(dir);
  bad["sections"] = json::object();
  CHECK_THAT(error_of(bad), Catch::Contains("cfg.json: sections: unknown key (known keys: "));

  // Reactive batch learners get one cell per (rho, K, repetition); mcem one per |Q_n|.
  std::map<std::string, std::set<std::pair<int, int>>> cells;  // algorithm -> (Q, M)
  for (const auto& k : enumerate_cells(c)) cells[algorithm_name(k.algorithm)].insert({k.Q, k.M});
  CHECK(cells["awr"] == std::set<std::pair<int, int>>{{1, 1}});
  CHECK(cells["frequency"] == std::set<std::pair<int, int>>{{1, 1}});
  CHECK(cells["mcem"] == std::set<std::pair<int, int>>{{1, 1}, {2, 1}});
  CHECK(cells["isem-rollouts"] == std::set<std::pair<int, int>>{{1, 2}, {2, 2}});
}

TEST_CASE("a sweep with awr and mcem: simulated episodes, learning curves, and mcem's own seeds", "[registry][sweep]") {
  const auto dir = test_support::temp_path("registry_sweep");
  fs::remove_all(dir);
  const SweepConfig config = parse_sweep_config(base_config(dir), "cfg.json");
  SweepOptions options;
  options.threads = 2;
  const auto outcome = run_sweep(config, options);
  REQUIRE(outcome.complete);
  RecordStore store((dir / "records.jsonl").string());
  store.load();
  const auto records = with_simulated_episodes(config, store.records());
  const int rollout_episodes = config.isem().rollout_episodes;
  int mcem_cells = 0;
  for (const auto& [key, r] : records) {
    const std::string name = algorithm_name(key.algorithm);
    INFO(to_string(key));
    if (name == "mcem") {
      ++mcem_cells;
      // One curve point per iteration; the last one counts every episode the cell simulated,
      // at most T (N + 2V) (an iteration whose candidate equals its controller skips one V).
      REQUIRE(r.metrics.curve.size() == 3u);
      CHECK(r.metrics.curve.back().simulated_episodes == r.metrics.simulated_episodes);
      CHECK(r.metrics.simulated_episodes <= 3u * (12u + 2u * 8u));
      CHECK(r.metrics.simulated_episodes >= 3u * (12u + 8u));
    } else if (name == "isem-rollouts") {
      CHECK(r.metrics.simulated_episodes == static_cast<std::uint64_t>(r.metrics.poem_runs * rollout_episodes));
      CHECK(r.metrics.simulated_episodes > 0u);
    } else {
      CHECK(r.metrics.simulated_episodes == 0u);
    }
  }
  CHECK(mcem_cells == 4);  // 2 repetitions x 2 Q
  // "beats the frequency baseline" and "beats the expert" for every learner on its own; the
  // baseline is not compared with itself.
  std::set<std::string> claim_ids;
  for (const auto& c : json::parse(std::ifstream(dir / "claims.json"))) claim_ids.insert(c.at("id").get<std::string>());
  for (const char* learner : {"poem", "awr", "mcem", "isem-rollouts"}) {
    CHECK(claim_ids.count(std::string("frequency/") + learner) == 1);
    CHECK(claim_ids.count(std::string("expert/") + learner) == 1);
  }
  CHECK(claim_ids.count("expert/frequency") == 1);
  CHECK(claim_ids.count("frequency/frequency") == 0);
  CHECK(fs::exists(dir / "fig_learning_curve.svg"));
  std::ifstream gp(dir / "fig_onpolicy_value_q.gp");
  std::stringstream text;
  text << gp.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("advantage-weighted cloning (beyond the paper) [simulated episodes 0]"));

  // mcem learned from its own seeds: re-running it from seed_for(simulation) and evaluating on
  // seed_for(onpolicy) gives the record; none of its episodes' master seeds is one the sweep
  // uses for anything else (this fails if the cell drew from the evaluation's streams).
  const models::Scenario scenario = models::load_scenario(config.scenario);
  engine::ThreadPool pool(2);
  DataCache cache(config, scenario, scenario_hash(config.scenario), pool);
  const auto prepared = cache.prepared(0.85, 1, 30);
  const learning::Learner& mcem = *learning::find_learner("mcem");
  const auto& settings = config.settings_of(mcem);
  const json fields = settings.to_json()["mcem"];
  learning::McemSettings m;
  m.nodes = 2;
  m.iterations = fields["iterations"];
  m.episodes_per_iteration = fields["episodes_per_iteration"];
  m.validation_episodes = fields["validation_episodes"];
  m.epsilon = fields["epsilon"];
  m.em_steps = fields["em_steps"];
  m.noise = fields["noise"];
  const SarEpisodeSource source(scenario, scenario_hash(config.scenario));
  const std::uint64_t simulation = seed_for(config, 1, SeedPurpose::simulation);
  const auto result = learning::run_mcem(learning::frequency_controller(prepared->train, prepared->train.valid),
                                         learning::action_restrictions(prepared->train), source, m, simulation, pool);
  const std::uint64_t onpolicy = seed_for(config, 1, SeedPurpose::onpolicy);
  const auto on = evaluate_on_policy(scenario, controller_policy_factory(std::make_shared<const learning::JointController>(result.controller)),
                                     onpolicy, static_cast<std::size_t>(config.evaluation.onpolicy_episodes), pool);
  const CellKey key{algorithm_named("mcem"), 0.85, 30, 1, 2, 1};
  REQUIRE(records.count(key) == 1);
  CHECK(records.at(key).metrics.onpolicy_value == on.discounted_return.mean);
  std::set<std::uint64_t> others;
  for (int rep = 0; rep < config.repetitions; ++rep)
    for (SeedPurpose p : {SeedPurpose::train, SeedPurpose::eval, SeedPurpose::test, SeedPurpose::onpolicy,
                          SeedPurpose::learning, SeedPurpose::reference, SeedPurpose::rollouts})
      others.insert(seed_for(config, rep, p));
  for (int i = 0; i < m.iterations; ++i) {
    const auto s = learning::mcem_seeds(simulation, i);
    CHECK(others.count(s.collection) == 0);
    CHECK(others.count(s.validation) == 0);
  }
  fs::remove_all(dir);
}
