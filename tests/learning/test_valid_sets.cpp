// The executed policy (learning/valid_sets.hpp): restricted Dirichlet sampling, projection onto
// the initiation sets, and that switching the restriction off reproduces the code before it.
#include <bit>
#include <cstdint>
#include <cstring>

#include <catch2/catch.hpp>

#include "learning/controller_executor.hpp"
#include "learning/dataset.hpp"
#include "learning/isem.hpp"
#include "learning/learning_data.hpp"
#include "learning/valid_sets.hpp"
#include "tests/learning/synthetic.hpp"

using namespace learning;
using learning::testing::synthetic_dataset;

namespace {

// Every parameter's bits, in storage order: equal fingerprints mean bit-identical controllers.
std::uint64_t fingerprint(const JointController& j) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto add = [&](const double* p, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto bits = std::bit_cast<std::uint64_t>(p[i]);
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xff;
        h *= 0x100000001b3ULL;
      }
    }
  };
  for (const auto& c : j.agents) {
    add(c.mu.data(), c.mu.size());
    add(c.lambda0.data(), c.lambda0.size());
    add(c.delta.data(), c.delta.size());
    add(c.lambda.data(), c.lambda.size());
  }
  return h;
}

// A synthetic dataset whose agents allow, at observation o, the macro-actions {o % M, (o+1) % M}.
Dataset restricted_dataset(std::size_t episodes) {
  Dataset d = synthetic_dataset({2, 4, 3, 4, 2, 0.5, 0.9, 21}, episodes);
  for (auto& a : d.header.agents) {
    a.valid.assign(static_cast<std::size_t>(a.observations * a.actions), 0);
    for (int o = 0; o < a.observations; ++o) {
      a.valid[static_cast<std::size_t>(o * a.actions + o % a.actions)] = 1;
      a.valid[static_cast<std::size_t>(o * a.actions + (o + 1) % a.actions)] = 1;
    }
  }
  for (auto& e : d.episodes)
    for (auto& x : e.decisions) x.action = (x.observation + static_cast<int>(x.time) % 2) % 3;
  // Decision 0 of every agent at observation 0, so lambda0 has one common set {0, 1}.
  for (auto& e : d.episodes)
    for (auto& x : e.decisions)
      if (x.time == 0.0) {
        x.observation = 0;
        x.action = 0;
      }
  return d;
}

bool valid(const LearningData& d, int n, int o, int m) {
  const auto M = static_cast<std::size_t>(d.actions[static_cast<std::size_t>(n)]);
  return d.valid[static_cast<std::size_t>(n)][static_cast<std::size_t>(o) * M + static_cast<std::size_t>(m)] != 0;
}

}  // namespace

TEST_CASE("restricted sampling puts mass on the initiation sets only; projection is then the identity",
          "[valid_sets]") {
  const LearningData data = prepare(restricted_dataset(20));
  REQUIRE(data.has_valid_sets());
  const auto restrictions = action_restrictions(data);
  REQUIRE(restrictions.size() == 2);
  CHECK(restrictions[0].lambda0 == ValidMask{1, 1, 0});
  const std::vector<int> nodes{3};
  engine::RandomStream stream(4, {2});
  const JointController c = sample_restricted_joint_controller(data.shapes(nodes), restrictions, stream);
  validate(c);
  for (int n = 0; n < 2; ++n) {
    const Controller& a = c.agents[static_cast<std::size_t>(n)];
    for (int q = 0; q < a.nodes(); ++q) {
      CHECK(a.lambda0(q, 2) == 0.0);
      CHECK(a.lambda0(q, 0) > 0.0);
      for (int o = 0; o < a.observations(); ++o)
        for (int m = 0; m < a.actions(); ++m) CHECK((a.lambda_at(q, o, m) > 0.0) == valid(data, n, o, m));
    }
  }
  // Projection leaves a controller that is already restricted as it is (up to the rounding of
  // renormalizing rows that sum to 1).
  const JointController p = executed_controller(c, data);
  for (std::size_t n = 0; n < 2; ++n) {
    CHECK((p.agents[n].lambda - c.agents[n].lambda).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((p.agents[n].lambda0 - c.agents[n].lambda0).cwiseAbs().maxCoeff() < 1e-15);
  }
  // Without restrictions, restricted sampling is plain sampling, draw for draw.
  engine::RandomStream a(9, {1}), b(9, {1});
  CHECK(fingerprint(sample_restricted_joint_controller(data.shapes(nodes), {}, a)) ==
        fingerprint(sample_joint_controller(data.shapes(nodes), b)));
}

TEST_CASE("the projected controller gives the executor's probabilities", "[valid_sets]") {
  const LearningData data = prepare(restricted_dataset(10));
  const std::vector<int> nodes{1};
  engine::RandomStream stream(3, {3});
  const JointController raw = sample_joint_controller(data.shapes(nodes), stream);  // mass everywhere
  const JointController executed = executed_controller(raw, data);
  // A reactive controller's executor probability of m at observation o is the projected row.
  for (int n = 0; n < 2; ++n) {
    const auto un = static_cast<std::size_t>(n);
    ControllerExecutor exec(raw.agents[un]);
    engine::RandomStream s(1, {});
    exec.reset(s);
    for (int o = 0; o < raw.agents[un].observations(); ++o) {
      std::vector<bool> mask(3);
      for (int m = 0; m < 3; ++m) mask[static_cast<std::size_t>(m)] = valid(data, n, o, m);
      const auto choice = exec.act(o, mask, false);
      CHECK(choice.probability == Approx(executed.agents[un].lambda_at(0, o, choice.action)).epsilon(1e-15));
      double mass = 0.0;
      for (int m = 0; m < 3; ++m) mass += valid(data, n, o, m) ? executed.agents[un].lambda_at(0, o, m) : 0.0;
      CHECK(mass == Approx(1.0).epsilon(1e-15));
    }
  }
  // A row with no mass on the valid set becomes uniform over it.
  JointController empty = raw;
  for (int m = 0; m < 3; ++m) empty.agents[0].lambda_at(0, 1, m) = m == 0 ? 1.0 : 0.0;  // o = 1 allows {1, 2}
  const JointController fixed = executed_controller(empty, data);
  CHECK(fixed.agents[0].lambda_at(0, 1, 0) == 0.0);
  CHECK(fixed.agents[0].lambda_at(0, 1, 1) == 0.5);
  CHECK(fixed.agents[0].lambda_at(0, 1, 2) == 0.5);
}

TEST_CASE("with the restriction off, iSEM reproduces the controller stored by the code before it", "[valid_sets]") {
  // tests/data: two SAR datasets of format 1 written by macdec 0.1.0 before initiation sets existed
  // (`collect -K 40 --seed 7 --rho 0.85`, `-K 25 --seed 8`), and the fingerprint of the controller
  // that `learn --algo isem --Q 2 --M 3 --seed 11 --tmax 3` writes from them. (The fingerprint
  // changed once since: when the E-step's blocks got scales of their own, docs/learning.md "Block
  // scales", rows whose counts had underflowed at the global scale came out exactly.)
  const Dataset train = load_dataset(MACDEC_SOURCE_DIR "/tests/data/v1_train_k40.jsonl");
  const Dataset eval = load_dataset(MACDEC_SOURCE_DIR "/tests/data/v1_eval_k25.jsonl");
  CHECK(train.header.format_version == 1);
  IsemConfig config;
  config.slots = 3;
  config.max_iterations = 3;
  config.seed = 11;
  config.restrict_to_initiation_sets = false;
  engine::ThreadPool pool(2);
  const std::vector<int> nodes{2};
  const IsemResult result = run_isem(prepare(train), prepare(eval), nodes, config, pool);
  CHECK(fingerprint(result.best) == 0x165153cb95f3e092ULL);
  // Version 1 carries no sets, so the restriction has nothing to act on: the same controller.
  config.restrict_to_initiation_sets = true;
  CHECK(fingerprint(run_isem(prepare(train), prepare(eval), nodes, config, pool).best) == fingerprint(result.best));
}
