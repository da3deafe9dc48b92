// The E-step on a collected dataset: `bench_estep_data DATASET [Q]` prints the thread CPU time
// of one E-step (1 thread, 8 chunks, best and median of 11 after 3 warm-ups) for a Dirichlet(1)
// controller with |Q| nodes (default 10). On SAR data most backward passes take the exact
// branch (block scales, learning/e_step.hpp), unlike bench_learning's synthetic data, where
// none do. Uses only API that predates the block scales, so the same file builds against the
// commit before them (scripts/estep_before_after.sh).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "engine/random_stream.hpp"
#include "engine/thread_pool.hpp"
#include "learning/dataset.hpp"
#include "learning/e_step.hpp"
#include "learning/learning_data.hpp"

namespace {
double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_estep_data DATASET [Q]\n");
    return 2;
  }
  const int Q = argc > 2 ? std::atoi(argv[2]) : 10;
  if (Q < 1) {
    std::fprintf(stderr, "bench_estep_data: Q must be >= 1\n");
    return 2;
  }
  const learning::LearningData d = learning::prepare(learning::load_dataset(argv[1]));
  engine::RandomStream s(3, {});
  const std::vector<int> nodes{Q};
  const learning::JointController jc = learning::sample_joint_controller(d.shapes(nodes), s);
  learning::EStep e_step(d, d.shapes(nodes), 8);
  engine::ThreadPool pool(1);  // runs on this thread, so its CPU time is the E-step's
  for (int i = 0; i < 3; ++i) e_step.run(jc, pool);
  std::vector<double> t(11);
  for (double& x : t) {
    const double a = thread_cpu();
    e_step.run(jc, pool);
    x = thread_cpu() - a;
  }
  std::sort(t.begin(), t.end());
  std::printf("thread CPU time: %.3f ms per E-step (best of 11; median %.3f), |Q| = %d, K = %zu\n", t[0] * 1e3,
              t[5] * 1e3, Q, d.episodes);
  return 0;
}
