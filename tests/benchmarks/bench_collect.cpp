// Data collection throughput (episodes/s with 1 and 2 threads) and dataset load speed
// (episodes/s), measured in one run; the ratios are what to compare across machines.
#include <chrono>
#include <cstdio>

#include "bench_timer.hpp"
#include <filesystem>

#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "learning/dataset.hpp"
#include "learning/learning_data.hpp"

namespace {
using bench::seconds;
}  // namespace

int main(int argc, char** argv) {
  const std::size_t episodes = argc > 1 ? std::stoul(argv[1]) : 2000;
  experiments::CollectionRequest request;
  request.scenario_path = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  request.rho = 0.85;
  request.seed = 1;
  request.episodes = episodes;
  learning::Dataset data;
  engine::ThreadPool one(1), two(2);
  const double t1 = seconds([&] { data = experiments::collect_dataset(request, one); });
  const double t2 = seconds([&] { data = experiments::collect_dataset(request, two); });
  const auto path = std::filesystem::temp_directory_path() / "macdec_bench_collect.jsonl";
  const double t_save = seconds([&] { learning::save_dataset(data, path); });
  learning::Dataset loaded;
  const double t_load = seconds([&] { loaded = learning::load_dataset(path); });
  learning::LearningData prepared;
  const double t_prepare = seconds([&] { prepared = learning::prepare(loaded); });
  std::printf("collect, 1 thread:   %8.0f episodes/s\n", episodes / t1);
  std::printf("collect, 2 threads:  %8.0f episodes/s  (speed-up %.2fx)\n", episodes / t2, t1 / t2);
  std::printf("save:                %8.0f episodes/s  (%.1f MB)\n", episodes / t_save,
              static_cast<double>(std::filesystem::file_size(path)) / 1e6);
  std::printf("load + validate:     %8.0f episodes/s  (%.2fx the 1-thread collection rate)\n", episodes / t_load,
              t1 / t_load);
  std::printf("prepare for EM:      %8.0f episodes/s\n", episodes / t_prepare);
  std::filesystem::remove(path);
  return 0;
}
