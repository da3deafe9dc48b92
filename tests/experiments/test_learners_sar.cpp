// awr on SAR data (docs/learning.md, "awr", "mcem").
#include <cstring>
#include <limits>

#include <catch2/catch.hpp>

#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "learning/awr.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/learning_data.hpp"
#include "learning/valid_sets.hpp"
#include "models/scenario.hpp"

using namespace experiments;

namespace {

const std::string kScenario = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";

bool same_bits(const learning::JointController& a, const learning::JointController& b) {
  if (a.agents.size() != b.agents.size()) return false;
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
  };
  for (std::size_t n = 0; n < a.agents.size(); ++n)
    if (!same(a.agents[n].mu, b.agents[n].mu) || !same(a.agents[n].lambda0, b.agents[n].lambda0) ||
        !same(a.agents[n].delta, b.agents[n].delta) || !same(a.agents[n].lambda, b.agents[n].lambda))
      return false;
  return true;
}

learning::LearningData collected(std::size_t K, double rho, std::uint64_t seed) {
  engine::ThreadPool pool(2);
  CollectionRequest r;
  r.scenario_path = kScenario;
  r.rho = rho;
  r.seed = seed;
  r.episodes = K;
  return learning::prepare(collect_dataset(r, pool));
}

}  // namespace

TEST_CASE("awr with beta = +inf and greedy is exactly the frequency baseline on collected SAR data", "[awr][collect]") {
  for (double rho : {0.5, 0.85}) {
    const auto data = collected(60, rho, 12);
    learning::AwrSettings s;
    s.beta = std::numeric_limits<double>::infinity();
    CHECK(same_bits(learning::awr_controller(data, s), learning::frequency_controller(data, data.valid)));
    // A finite beta weighs the choices: on this data some row differs from the counts' argmax.
    s.beta = 0.25;
    CHECK_FALSE(same_bits(learning::awr_controller(data, s), learning::frequency_controller(data, data.valid)));
  }
}
