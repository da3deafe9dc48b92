// Collecting with a controller (docs/learning.md, "Collecting with a controller"): the SAR and
// the .dpomdp episode sources, the recorded probabilities (nodes summed out), the header, and
// `macdec collect --controller` followed by `macdec evaluate`.
#include <cmath>
#include <fstream>
#include <memory>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/dpomdp/dpomdp_episode_source.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/episode_source.hpp"
#include "learning/estimators.hpp"
#include "learning/learning_data.hpp"
#include "learning/valid_sets.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/scenario.hpp"
#include "tests/run_macdec.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;

namespace {

const std::string kScenario = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
const std::string kDecTiger = std::string(MACDEC_SOURCE_DIR) + "/configs/problems/dectiger.dpomdp";

const SarEpisodeSource& sar_source() {
  static const SarEpisodeSource source(models::load_scenario(kScenario), scenario_hash(kScenario));
  return source;
}

// A Dirichlet controller with |Q| nodes drawn over the whole macro-action sets (not restricted):
// the executor masks it, so only its projection is the policy that runs.
learning::JointController random_controller(const learning::DatasetHeader& h, int Q, std::uint64_t seed) {
  std::vector<learning::ControllerShape> shapes;
  for (const auto& a : h.agents) shapes.push_back({Q, a.observations, a.actions});
  engine::RandomStream stream(seed, {3});
  return learning::sample_joint_controller(shapes, stream);
}

int valid_count(const learning::AgentSpec& a, int o) {
  if (!a.has_valid_sets()) return a.actions;
  int c = 0;
  for (int m = 0; m < a.actions; ++m) c += a.valid[static_cast<std::size_t>(o * a.actions + m)] ? 1 : 0;
  return c;
}

}  // namespace

TEST_CASE("E = 0: eq1, WIS, WPDIS (and clipped) of the controller on its own SAR data are the mean return, ESS = K",
          "[collect][controller]") {
  // The recorded probability is the behaviour's with the nodes summed out, so every importance
  // weight of the executed controller is 1 (were the sampled node's probability recorded, the
  // weights at |Q| = 3 would not be 1).
  engine::ThreadPool pool(2);
  const std::size_t K = 40;
  for (int Q : {1, 3}) {
    const auto controller = random_controller(sar_source().header(), Q, 17);
    const learning::Dataset data = sar_source().run(controller, 0.0, 5, K, pool);
    const auto mean = learning::mean_return(data);
    const learning::LearningData prepared = learning::prepare(data);
    const auto executed = learning::executed_controller(controller, prepared);
    for (const auto& e : learning::estimate(prepared, executed, learning::all_estimators())) {
      CAPTURE(Q, learning::estimator_name(e.estimator));
      REQUIRE(e.defined);
      CHECK(e.value == Approx(mean.mean).epsilon(1e-9));
      CHECK(e.effective_sample_size == Approx(static_cast<double>(K)).epsilon(1e-9));
    }
    // The header names the controller and E; the rest is the scenario's.
    CHECK(data.header.behaviour_controller == controller_fingerprint(controller));
    CHECK(data.header.behaviour_controller.size() == 16u);
    CHECK(data.header.behaviour_epsilon == 0.0);
    CHECK(data.header.behaviour_policy == "controller");
    CHECK(data.header.scenario_hash == scenario_hash(kScenario));
    // On-policy in the simulator: the same episodes give the same mean.
    const auto direct = evaluate_on_policy(sar_source().scenario(),
                                           controller_policy_factory(std::make_shared<const learning::JointController>(controller)),
                                           5, K, pool);
    CHECK(mean.mean == Approx(direct.discounted_return.mean).epsilon(1e-12));
  }
}

TEST_CASE("E = 1 records the random policy's probabilities; E in between the mixture's", "[collect][controller]") {
  engine::ThreadPool pool(2);
  const auto& h = sar_source().header();
  const auto controller = random_controller(h, 3, 23);
  const learning::Dataset random = sar_source().run(controller, 1.0, 8, 20, pool);
  std::size_t decisions = 0;
  for (const auto& e : random.episodes)
    for (const auto& d : e.decisions) {
      ++decisions;
      CHECK(d.probability == 1.0 / valid_count(h.agents[static_cast<std::size_t>(d.agent)], d.observation));
    }
  CHECK(decisions > 100u);
  // The uniform policy of collect --policy random records the same numbers on its episodes.
  engine::ThreadPool inline_pool(1);
  CollectionRequest r;
  r.scenario_path = kScenario;
  r.policy = "random";
  r.seed = 8;
  r.episodes = 5;
  for (const auto& e : collect_dataset(r, inline_pool).episodes)
    for (const auto& d : e.decisions)
      CHECK(d.probability == 1.0 / valid_count(h.agents[static_cast<std::size_t>(d.agent)], d.observation));
  // E = 0.3: the executed controller's weights are 1 on its own mixed data only when mixed
  // likewise; eq. 1 of the unmixed controller is then a proper importance-sampling estimate
  // (weights not all 1).
  const learning::Dataset mixed = sar_source().run(controller, 0.3, 8, 20, pool);
  CHECK(mixed.header.behaviour_epsilon == 0.3);
  CHECK(mixed.header.rho == Approx(0.7));
  const auto prepared = learning::prepare(mixed);
  const auto v = learning::estimate(prepared, learning::executed_controller(controller, prepared),
                                    std::vector<learning::Estimator>{learning::Estimator::wis});
  CHECK(v[0].effective_sample_size < 20.0 - 1e-6);
}

TEST_CASE("episode sources give the same dataset whatever the pool size", "[collect][controller]") {
  engine::ThreadPool one(1), two(2);
  const auto controller = random_controller(sar_source().header(), 2, 5);
  const auto a = sar_source().run(controller, 0.2, 3, 12, one), b = sar_source().run(controller, 0.2, 3, 12, two);
  CHECK(a.episodes == b.episodes);
  CHECK(a.header == b.header);
  const auto model = models::dpomdp::load_dpomdp(kDecTiger);
  const dpomdp::DpomdpEpisodeSource source(model, 4, 1.0);
  const auto c = random_controller(source.header(), 2, 6);
  const auto x = source.run(c, 0.2, 3, 50, one), y = source.run(c, 0.2, 3, 50, two);
  CHECK(x.episodes == y.episodes);
  CHECK(x.header.behaviour_controller == controller_fingerprint(c));
}

TEST_CASE("on Dec-Tiger, E = 0 gives weights 1 and E = 1 the uniform probabilities", "[collect][controller][dpomdp]") {
  engine::ThreadPool pool(2);
  const auto model = models::dpomdp::load_dpomdp(kDecTiger);
  const dpomdp::DpomdpEpisodeSource source(model, 4, 0.9);
  for (int Q : {1, 3}) {
    const auto c = random_controller(source.header(), Q, 40 + static_cast<std::uint64_t>(Q));
    const auto data = source.run(c, 0.0, 2, 200, pool);
    const auto mean = learning::mean_return(data);
    const auto prepared = learning::prepare(data);
    for (const auto& e : learning::estimate(prepared, c,
                                               std::vector<learning::Estimator>{learning::Estimator::eq1, learning::Estimator::wis,
                                                                                learning::Estimator::wpdis})) {
      CAPTURE(Q, learning::estimator_name(e.estimator));
      CHECK(e.value == Approx(mean.mean).epsilon(1e-9));
      CHECK(e.effective_sample_size == Approx(200.0).epsilon(1e-9));
    }
    for (const auto& e : source.run(c, 1.0, 2, 20, pool).episodes)
      for (const auto& d : e.decisions) CHECK(d.probability == 1.0 / model.actions(d.agent));
  }
}

TEST_CASE("the header's controller keys round-trip and are refused alone", "[collect][controller][dataset]") {
  const auto dir = test_support::fresh_temp_dir("controller-header");
  engine::ThreadPool pool(1);
  const auto controller = random_controller(sar_source().header(), 1, 2);
  const auto data = sar_source().run(controller, 0.25, 1, 2, pool);
  learning::save_dataset(data, dir / "d.jsonl");
  const auto back = learning::load_dataset(dir / "d.jsonl");
  CHECK(back.header == data.header);
  const std::string text = test_support::read_text(dir / "d.jsonl");
  const auto header = nlohmann::json::parse(text.substr(0, text.find('\n')));
  CHECK(header["behaviour"]["controller"] == controller_fingerprint(controller));
  CHECK(header["behaviour"]["epsilon"] == 0.25);
  // Only one of the two keys: refused, naming the missing one.
  auto broken = header;
  broken["behaviour"].erase("epsilon");
  std::ofstream(dir / "e.jsonl") << broken.dump() << '\n' << text.substr(text.find('\n') + 1);
  try {
    (void)learning::load_dataset(dir / "e.jsonl");
    FAIL("loaded a header with behaviour.controller but no behaviour.epsilon");
  } catch (const engine::InputError& e) {
    CHECK(std::string(e.what()) == (dir / "e.jsonl").string() +
                                       ":1: behaviour.epsilon: expected behaviour.controller and behaviour.epsilon "
                                       "together (a collection with a controller names both), got only one");
  }
}

TEST_CASE("macdec collect --controller C --epsilon 0, then evaluate: ESS = K and eq1 = wis", "[collect][controller][cli]") {
  const auto dir = test_support::fresh_temp_dir("collect-controller-cli");
  const auto controller = random_controller(sar_source().header(), 3, 31);
  learning::save_controller(controller, dir / "c.json");
  const std::string c = (dir / "c.json").string(), d = (dir / "d.jsonl").string();
  REQUIRE(test_support::run_macdec_logged("collect --scenario " + kScenario + " --controller " + c +
                                              " --epsilon 0 -K 30 --seed 4 --threads 2 --out " + d,
                                          dir / "collect.log") == 0);
  REQUIRE(test_support::run_macdec("evaluate --data " + d + " --controller " + c + " --estimators eq1,wis",
                                   dir / "out.json", dir / "err.txt") == 0);
  const auto out = nlohmann::json::parse(test_support::read_text(dir / "out.json"));
  const auto& est = out["off_policy"]["estimators"];
  CHECK(est["eq1"]["ess"].get<double>() == Approx(30.0).epsilon(1e-9));
  CHECK(est["wis"]["ess"].get<double>() == Approx(30.0).epsilon(1e-9));
  CHECK(est["eq1"]["value"].get<double>() == Approx(est["wis"]["value"].get<double>()).epsilon(1e-9));
  const auto data = learning::load_dataset(d);
  CHECK(data.header.behaviour_controller == controller_fingerprint(controller));
  CHECK(est["eq1"]["value"].get<double>() == Approx(learning::mean_return(data).mean).epsilon(1e-9));
  // Bad combinations are refused in one line, before anything runs.
  CHECK(test_support::run_macdec("collect --scenario " + kScenario + " --epsilon 0.1 -K 3 --out " + d + ".x",
                                 dir / "o1", dir / "e1") != 0);
  CHECK(test_support::read_text(dir / "e1").find("--epsilon goes with --controller FILE") != std::string::npos);
  CHECK(test_support::run_macdec("collect --scenario " + kScenario + " --controller " + c + " --epsilon 1.5 -K 3 --out " +
                                     d + ".y",
                                 dir / "o2", dir / "e2") != 0);
  CHECK(test_support::read_text(dir / "e2").find("--epsilon must be in [0, 1]") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(d + ".y"));
}

TEST_CASE("macdec collect --problem --controller C --epsilon E names the controller in the header",
          "[collect][controller][cli][dpomdp]") {
  const auto dir = test_support::fresh_temp_dir("collect-controller-dpomdp");
  const auto model = models::dpomdp::load_dpomdp(kDecTiger);
  const dpomdp::DpomdpEpisodeSource source(model, 3, 1.0);
  const auto controller = random_controller(source.header(), 2, 8);
  learning::save_controller(controller, dir / "c.json");
  const std::string d = (dir / "d.jsonl").string();
  REQUIRE(test_support::run_macdec_logged("collect --problem " + kDecTiger + " --horizon 3 --discount 1 --controller " +
                                              (dir / "c.json").string() + " --epsilon 0.2 -K 25 --seed 6 --out " + d,
                                          dir / "log") == 0);
  const auto data = learning::load_dataset(d);
  engine::ThreadPool pool(1);
  const auto direct = source.run(controller, 0.2, 6, 25, pool);
  CHECK(data.episodes == direct.episodes);
  CHECK(data.header.behaviour_controller == controller_fingerprint(controller));
  CHECK(data.header.behaviour_epsilon == 0.2);
}
