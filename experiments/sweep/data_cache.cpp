#include "experiments/sweep/data_cache.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "engine/random_stream.hpp"
#include "experiments/data_collection.hpp"

namespace experiments {

namespace fs = std::filesystem;

DataCache::DataCache(const SweepConfig& config, const models::Scenario& scenario, std::string hash,
                     engine::ThreadPool& pool)
    : config_(config), scenario_(scenario), hash_(std::move(hash)), pool_(pool),
      dir_(fs::path(config.output_dir) / "cache") {
  int max_k = 0;
  for (int k : config_.grid.K) max_k = std::max(max_k, k);
  // The datasets are collected at the largest size any cell needs (episode k is the same at
  // every size) and sliced.
  for (const auto& s : config_.axis_settings) {
    max_eval_ = std::max(max_eval_, s.evaluation.eval_episodes(max_k));
    max_test_ = std::max(max_test_, s.evaluation.test_episodes);
  }
  for (const auto& s : config_.axis_settings) test_sizes_vary_ = test_sizes_vary_ || s.evaluation.test_episodes != max_test_;
}

std::shared_ptr<const RepetitionData> DataCache::get(double rho, int repetition) {
  std::shared_ptr<Slot<RepetitionData>> slot;
  {
    std::lock_guard lock(mutex_);
    auto& s = slots_[{rho, repetition}];
    if (!s) s = std::make_shared<Slot<RepetitionData>>();
    slot = s;
  }
  std::call_once(slot->once, [&] { slot->data = build(rho, repetition); });
  return slot->data;
}

std::shared_ptr<const PreparedData> DataCache::prepared(double rho, int repetition, int K, int eval_episodes) {
  std::shared_ptr<Slot<PreparedData>> slot;
  {
    std::lock_guard lock(mutex_);
    auto& s = prepared_[{rho, repetition, K, eval_episodes}];
    if (!s) s = std::make_shared<Slot<PreparedData>>();
    slot = s;
  }
  std::call_once(slot->once, [&] {
    const auto data = get(rho, repetition);
    auto out = std::make_shared<PreparedData>();
    out->train = learning::prepare(learning::slice(data->train, 0, static_cast<std::size_t>(K)));
    out->eval = learning::prepare(learning::slice(data->eval, 0, static_cast<std::size_t>(eval_episodes)));
    slot->data = std::move(out);
  });
  return slot->data;
}

std::shared_ptr<const learning::LearningData> DataCache::test(double rho, int repetition, int episodes) {
  const auto data = get(rho, repetition);
  // The whole D_test: no copy (the only size without an axis of it).
  if (episodes == max_test_) return std::shared_ptr<const learning::LearningData>(data, &data->test);
  std::shared_ptr<Slot<learning::LearningData>> slot;
  {
    std::lock_guard lock(mutex_);
    auto& s = tests_[{rho, repetition, episodes}];
    if (!s) s = std::make_shared<Slot<learning::LearningData>>();
    slot = s;
  }
  std::call_once(slot->once, [&] {
    slot->data = std::make_shared<const learning::LearningData>(
        learning::prepare(learning::slice(data->test_episodes, 0, static_cast<std::size_t>(episodes))));
  });
  return slot->data;
}

learning::Dataset DataCache::dataset(const char* purpose, double rho, std::uint64_t seed, std::size_t episodes,
                                     double& seconds) {
  std::ostringstream name;
  name << purpose << "_" << hash_ << "_rho" << rho << "_seed" << seed << "_n" << episodes << ".jsonl";
  const fs::path path = dir_ / name.str();
  if (fs::exists(path)) {
    learning::Dataset cached = learning::load_dataset(path, hash_);
    // A cache of format 1 carries no initiation sets: collect again rather than learn without them.
    bool sets = true;
    for (const auto& a : cached.header.agents) sets = sets && a.has_valid_sets();
    if (sets) return cached;
  }
  const auto t0 = std::chrono::steady_clock::now();
  CollectionRequest request;
  request.policy = "behaviour";
  request.rho = rho;
  request.seed = seed;
  request.episodes = episodes;
  learning::Dataset data = collect_dataset(scenario_, hash_, request, pool_);
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::create_directories(dir_);
  learning::save_dataset(data, path);  // atomic, safe for concurrent shards and MPI ranks
  return data;
}

std::shared_ptr<const RepetitionData> DataCache::build(double rho, int repetition) {
  auto out = std::make_shared<RepetitionData>();
  int max_k = 0;
  for (int k : config_.grid.K) max_k = std::max(max_k, k);
  out->train = dataset("train", rho, seed_for(config_, repetition, SeedPurpose::train), static_cast<std::size_t>(max_k),
                       out->collect_seconds);
  out->eval = dataset("eval", rho, seed_for(config_, repetition, SeedPurpose::eval), static_cast<std::size_t>(max_eval_),
                      out->collect_seconds);
  auto test = dataset("test", rho, seed_for(config_, repetition, SeedPurpose::test), static_cast<std::size_t>(max_test_),
                      out->collect_seconds);
  out->test = learning::prepare(test);
  if (test_sizes_vary_) out->test_episodes = std::move(test);
  return out;
}

}  // namespace experiments
