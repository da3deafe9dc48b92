// Sweep scaling: one small sweep run by the real program with 1 and 2 threads, and under mpirun
// with 2 and 3 ranks (rank 0 dispatches, the others run cells with 1 thread each), beside the
// speed-up of a trivially parallel loop measured in the same run (how much of the second core is
// free on a shared machine). The dispatcher's overhead per cell is the 2-rank run (one worker)
// against the 1-thread run, divided by the cells. Every run's records must be the same.
//
// usage: bench_scaling [repetitions]   (cells = 2 K x 2 Q x (PoEM + iSEM M = 2) x repetitions)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_timer.hpp"
#include "engine/io/child_process.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/sweep/records.hpp"

namespace fs = std::filesystem;

namespace {

nlohmann::json sweep_config(const fs::path& out, int repetitions) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "name": "bench_scaling",
    "grid": {"rho": [0.85], "K": [20, 40], "M": [2], "Q": [1, 2]},
    "algorithms": ["poem", "isem"], "seed": 5,
    "poem": {"max_iterations": 60},
    "isem": {"epsilon": 0.05, "t_max": 3},
    "evaluation": {"eval_min": 10, "test_episodes": 100, "onpolicy_episodes": 200, "reference_episodes": 50}
  })");
  j["repetitions"] = repetitions;
  j["scenario"] = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  j["output_dir"] = out.string();
  return j;
}

std::vector<std::string> records(const fs::path& dir) {
  experiments::RecordStore store((dir / "records.jsonl").string());
  store.load();
  std::vector<std::string> out;
  for (const auto& [key, r] : store.records()) out.push_back(experiments::to_json(r, false).dump());
  return out;
}

struct Run {
  std::string label;
  std::vector<std::string> prefix;  // mpirun ... or empty
  int threads = 1;
  int workers = 1;  // cores doing cells
  double seconds = 0.0;
  bool ok = false;
};

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::stoi(argv[1]) : 3;
  const int cells = 2 * 2 * 2 * repetitions;
  const fs::path base = fs::temp_directory_path() / ("macdec_bench_scaling_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);

  std::vector<Run> runs = {{"1 process, 1 thread", {}, 1, 1},
                           {"1 process, 2 threads", {}, 2, 2}};
#if MACDEC_WITH_MPI
  const std::vector<std::string> mpirun = {"mpirun", "--allow-run-as-root", "--oversubscribe", "-np"};
  auto with_ranks = [&](int n) {
    auto v = mpirun;
    v.push_back(std::to_string(n));
    return v;
  };
  runs.push_back({"mpirun, 2 ranks (1 worker)", with_ranks(2), 1, 1});
  runs.push_back({"mpirun, 3 ranks (2 workers)", with_ranks(3), 1, 2});
#endif
  std::vector<std::string> first;
  bool same = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    auto& run = runs[i];
    const fs::path out = base / ("run" + std::to_string(i));
    const fs::path config = base / ("config" + std::to_string(i) + ".json");
    std::ofstream(config) << sweep_config(out, repetitions).dump(2);
    engine::ChildProcess child;
    child.argv = run.prefix;
    for (const std::string& a : {std::string(MACDEC_BINARY), std::string("sweep"), config.string(), std::string("--threads"),
                                std::to_string(run.threads), std::string("--no-figures")})
      child.argv.push_back(a);
    child.stdout_file = base / ("run" + std::to_string(i) + ".log");
    child.stderr_file = base / ("run" + std::to_string(i) + ".err");
    engine::ChildResult result;
    run.seconds = bench::seconds([&] { result = engine::run_child(child); });
    run.ok = result.ok();
    if (!run.ok) {
      std::fprintf(stderr, "bench_scaling: %s failed (see %s)\n", run.label.c_str(), child.stderr_file->c_str());
      continue;
    }
    const auto r = records(out);
    if (first.empty()) first = r;
    else same = same && r == first;
  }
  // The trivially parallel reference: the same independent work on 1 and 2 threads.
  double reference[2] = {0.0, 0.0};
  for (int threads = 1; threads <= 2; ++threads) {
    engine::ThreadPool pool(static_cast<unsigned>(threads));
    std::vector<double> out(4);
    reference[threads - 1] = bench::seconds([&] {
      pool.parallel_for(4, [&](std::size_t i) {
        double x = 0.0;
        for (int k = 0; k < 40'000'000; ++k) x += std::sqrt(static_cast<double>(k) + static_cast<double>(i));
        out[i] = x;
      });
    });
  }
  const double ideal = reference[0] / reference[1];
  std::printf("sweep scaling: %d cells (SAR, K 20 and 40, |Q| 1 and 2, PoEM + iSEM M = 2, %d repetitions)\n", cells,
              repetitions);
  std::printf("trivially parallel loop, 2 threads against 1: %.2fx\n", ideal);
  const double t1 = runs[0].ok ? runs[0].seconds : NAN;
  for (const auto& run : runs) {
    if (!run.ok) {
      std::printf("%-30s failed\n", run.label.c_str());
      continue;
    }
    std::printf("%-30s %7.2f s  speed-up %.2fx", run.label.c_str(), run.seconds, t1 / run.seconds);
    if (run.workers == 2) std::printf("  (%.0f%% of the loop's)", 100.0 * (t1 / run.seconds) / ideal);
    std::printf("\n");
  }
#if MACDEC_WITH_MPI
  if (runs[0].ok && runs[2].ok)
    std::printf("dispatcher overhead (2 ranks against 1 thread, mpirun start-up included): %.3f s per cell\n",
                (runs[2].seconds - runs[0].seconds) / cells);
#endif
  std::printf("records identical across runs: %s\n", same ? "yes" : "NO");
  fs::remove_all(base);
  return same ? 0 : 1;
}
