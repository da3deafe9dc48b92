#pragma once
// The datasets of a sweep (their seeds: seeds.hpp). A (rho, repetition) has one D_train
// and one D_eval, collected at the largest size any cell needs and sliced (episode k is the
// same whatever the size), and one D_test. They are cached on disk by their parameters (a
// resumed sweep reuses them) and in memory, with their prepared forms: every cell of the same
// (rho, repetition, K), PoEM, each iSEM and the baseline, shares one prepared D_train(K) and
// D_eval(K).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "engine/thread_pool.hpp"
#include "experiments/sweep/seeds.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "learning/dataset.hpp"
#include "learning/learning_data.hpp"
#include "models/scenario.hpp"

namespace experiments {

struct RepetitionData {
  learning::Dataset train, eval;
  learning::LearningData test;  // at the largest |D_test| of the sweep
  learning::Dataset test_episodes;  // kept only when an axis varies |D_test| (sliced per size)
  double collect_seconds = 0.0;
};

// D_train and D_eval of one (rho, repetition, K), prepared for learning.
struct PreparedData {
  learning::LearningData train, eval;
};

class DataCache {
 public:
  DataCache(const SweepConfig& config, const models::Scenario& scenario, std::string hash, engine::ThreadPool& pool);
  const std::string& scenario_hash() const { return hash_; }
  // Thread-safe; the first caller for a key builds it, the others wait for it.
  std::shared_ptr<const RepetitionData> get(double rho, int repetition);
  // D_train(K) and the first `eval_episodes` of D_eval.
  std::shared_ptr<const PreparedData> prepared(double rho, int repetition, int K, int eval_episodes);
  // ... with the config's |D_eval| for K (no evaluation axis).
  std::shared_ptr<const PreparedData> prepared(double rho, int repetition, int K) {
    return prepared(rho, repetition, K, config_.eval_episodes(K));
  }
  // The first `episodes` of D_test (an evaluation axis may vary its size).
  std::shared_ptr<const learning::LearningData> test(double rho, int repetition, int episodes);

 private:
  template <class T>
  struct Slot {
    std::once_flag once;
    std::shared_ptr<const T> data;
  };
  learning::Dataset dataset(const char* purpose, double rho, std::uint64_t seed, std::size_t episodes, double& seconds);
  std::shared_ptr<const RepetitionData> build(double rho, int repetition);

  const SweepConfig& config_;
  const models::Scenario& scenario_;
  std::string hash_;
  engine::ThreadPool& pool_;
  std::filesystem::path dir_;
  std::mutex mutex_;
  std::map<std::pair<double, int>, std::shared_ptr<Slot<RepetitionData>>> slots_;
  std::map<std::tuple<double, int, int, int>, std::shared_ptr<Slot<PreparedData>>> prepared_;
  std::map<std::tuple<double, int, int>, std::shared_ptr<Slot<learning::LearningData>>> tests_;
  int max_eval_ = 0, max_test_ = 0;  // over every evaluation setting of the sweep
  bool test_sizes_vary_ = false;
};

}  // namespace experiments
