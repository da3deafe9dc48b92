// Learning throughput on synthetic, SAR-sized data (4 agents, 200 observations, 7 macro-actions).
// Prints ratios measured in one run, since absolute times on shared machines are noisy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>

#include "bench_timer.hpp"

#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/e_step.hpp"
#include "learning/forward.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/isem.hpp"
#include "learning/m_step.hpp"
#include "learning/mcem.hpp"
#include "learning/poem.hpp"
#include "models/scenario.hpp"
#include "tests/learning/synthetic.hpp"

using namespace learning;
using learning::testing::SyntheticSpec;
using learning::testing::synthetic_dataset;

namespace {

using bench::seconds;

// CPU seconds of the calling thread (a shared machine's other load does not count).
template <class F>
double thread_cpu_seconds(F&& f) {
  timespec t0{}, t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  f();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  return static_cast<double>(t1.tv_sec - t0.tv_sec) + 1e-9 * static_cast<double>(t1.tv_nsec - t0.tv_nsec);
}

// Wall and process CPU seconds (all threads of this process) of a callable; cpu / (2 wall) is
// the share of the time both cores were busy with it.
struct Split {
  double wall = 0.0, cpu = 0.0;
  double busy() const { return wall > 0.0 ? cpu / (2.0 * wall) : 0.0; }
};
template <class F>
Split process_split(F&& f) {
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  return {wall, static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec)};
}

// 5. One mcem iteration on the SAR simulator (defaults N = V = 200, E = 0.1, 3 EM steps; |Q| = 3;
// init: the frequency baseline of 200 behaviour episodes at rho 0.85), 2 threads.
void bench_mcem() {
  std::printf("\n5. mcem iteration on SAR (|Q| = 3, N = V = 200, E = 0.1, 3 EM steps, 2 threads)\n");
  const std::string scenario_path = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json";
  const models::Scenario scenario = models::load_scenario(scenario_path);
  const experiments::SarEpisodeSource source(scenario, experiments::scenario_hash(scenario_path));
  engine::ThreadPool pool(2);
  experiments::CollectionRequest request;
  request.scenario_path = scenario_path;
  request.rho = 0.85;
  request.seed = 1;
  request.episodes = 200;
  const LearningData train = prepare(experiments::collect_dataset(scenario, source.header().scenario_hash, request, pool));
  const auto restrictions = action_restrictions(train);
  McemSettings settings;
  settings.nodes = 3;
  settings.iterations = 1;
  engine::RandomStream stream = mcem_start_stream(7);
  const JointController theta = mcem_start(frequency_controller(train, train.valid), 3, settings.noise, restrictions, stream);
  // The parts of an iteration, each timed on its own (wall and process CPU).
  Dataset collected;
  const Split simulation = process_split([&] { collected = source.run(theta, settings.epsilon, 11, 200, pool); });
  JointController candidate = theta;
  const Split em = process_split([&] {
    const LearningData d = prepare(collected);
    EStep e_step(d, d.shapes(std::vector<int>{3}), settings.e_step_chunks, settings.e_step_min_chunk_episodes);
    for (int s = 0; s < settings.em_steps; ++s) m_step(e_step.run(candidate, pool), d, candidate);
    e_step.run(candidate, pool);
    (void)objective_ess(d, candidate);
  });
  const Split validation = process_split([&] {
    (void)source.run(theta, 0.0, 12, 200, pool);
    (void)source.run(candidate, 0.0, 12, 200, pool);
  });
  const double total = simulation.wall + em.wall + validation.wall;
  auto row = [&](const char* name, const Split& s) {
    std::printf("   %-24s %8.3f s wall (%4.1f%%), %8.3f s CPU, both cores busy %5.1f%%\n", name, s.wall,
                100.0 * s.wall / total, s.cpu, 100.0 * s.busy());
  };
  row("simulation (N = 200)", simulation);
  row("E-steps + M-steps + ESS", em);
  row("validation (2 x V = 200)", validation);
  // The whole iteration through run_mcem, with its own split.
  McemResult r;
  const Split whole = process_split([&] { r = run_mcem(frequency_controller(train, train.valid), restrictions, source, settings, 7, pool); });
  const McemIteration& it = r.iterations.at(0);
  std::printf("   run_mcem, one iteration: %.3f s wall (simulation %.3f, EM %.3f, validation %.3f), %.3f s CPU, "
              "both cores busy %.1f%%; %zu episodes simulated, %.2f ms per episode\n",
              whole.wall, it.simulation_seconds, it.em_seconds, it.validation_seconds, whole.cpu, 100.0 * whole.busy(),
              r.simulated_episodes, 1e3 * (it.simulation_seconds + it.validation_seconds) /
                                         static_cast<double>(r.simulated_episodes));
}

template <class F>
double best_of(int runs, F&& f) {
  double best = 1e300;
  for (int i = 0; i < runs; ++i) best = std::min(best, seconds(f));
  return best;
}

SyntheticSpec sar_like(int decisions, std::uint64_t seed) { return {4, 200, 7, decisions, 3, 0.5, 0.99, seed}; }

// The per-sub-episode formulation: one backward pass from every epoch's last decision, so an
// episode costs O(J^2 |Q|^2). Same scaling as the library (one global reference). Returns the
// counts of agent 0's lambda, for comparison.
RowMatrix per_sub_episode_lambda(const LearningData& d, const JointController& jc) {
  const auto N = static_cast<std::size_t>(d.agents);
  std::size_t stride = 1;
  for (const auto& c : jc.agents) stride = std::max(stride, static_cast<std::size_t>(c.nodes()));
  RowMatrix alpha(static_cast<Eigen::Index>(d.max_episode_decisions), static_cast<Eigen::Index>(stride));
  std::vector<double> scale(d.max_episode_decisions), log_l(d.max_episode_decisions), v(stride), w(stride), u(stride);
  std::vector<AgentCounts> counts(N);
  for (std::size_t n = 0; n < N; ++n) {
    const auto& c = jc.agents[n];
    const auto rows = static_cast<Eigen::Index>(d.seen_observations[n].size()) * c.nodes();
    counts[n].mu = Eigen::VectorXd::Zero(c.nodes());
    counts[n].lambda0 = RowMatrix::Zero(c.nodes(), c.actions());
    counts[n].delta = RowMatrix::Zero(rows, c.nodes());
    counts[n].lambda = RowMatrix::Zero(rows, c.actions());
  }
  std::vector<double> all_log_w(d.total_epochs());
  double ref = -1e300;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t k = 0; k < d.episodes; ++k) {
      const std::size_t first = d.decision_begin[k * N];
      for (std::size_t n = 0; n < N; ++n) {
        const std::size_t b = d.decision_begin[k * N + n], J = d.decision_begin[k * N + n + 1] - b;
        detail::forward(jc.agents[n], detail::decisions_of(d, k, n), alpha.middleRows(static_cast<Eigen::Index>(b - first), static_cast<Eigen::Index>(J)),
                        std::span(scale).subspan(b - first, J), std::span(log_l).subspan(b - first, J));
      }
      for (std::size_t e = d.epoch_begin[k]; e < d.epoch_begin[k + 1]; ++e) {
        double lw = d.log_rt[e];
        for (std::size_t n = 0; n < N; ++n) {
          const int j = d.last[e * N + n];
          if (j >= 0) lw += log_l[d.decision_begin[k * N + n] - first + static_cast<std::size_t>(j)];
        }
        if (pass == 0) {
          all_log_w[e] = lw;
          ref = std::max(ref, lw);
          continue;
        }
        if (!std::isfinite(lw)) continue;
        const double x = std::exp(lw - ref);
        for (std::size_t n = 0; n < N; ++n) {
          const int je = d.last[e * N + n];
          if (je < 0) continue;
          const Controller& c = jc.agents[n];
          const int Q = c.nodes();
          const std::size_t b = d.decision_begin[k * N + n], pos = b - first;
          AgentCounts& cnt = counts[n];
          for (int q = 0; q < Q; ++q) v[static_cast<std::size_t>(q)] = 1.0 / Q;
          for (std::size_t j = static_cast<std::size_t>(je);; --j) {
            const double* a = alpha.row(static_cast<Eigen::Index>(pos + j)).data();
            double z = 0.0;
            for (int q = 0; q < Q; ++q) z += a[q] * v[static_cast<std::size_t>(q)];
            const int m = d.action[b + j];
            for (int q = 0; q < Q; ++q) {
              double& lam = j == 0 ? cnt.lambda0(q, m) : cnt.lambda_block(d.observation_slot[b + j])(q, m);
              lam += x * a[q] * v[static_cast<std::size_t>(q)] / z;
            }
            if (j == 0) break;
            const int o = d.observation[b + j];
            const auto D = c.delta_block(o);
            const auto L = c.lambda_block(o);
            for (int q2 = 0; q2 < Q; ++q2) w[static_cast<std::size_t>(q2)] = L(q2, m) * v[static_cast<std::size_t>(q2)];
            const double* ap = alpha.row(static_cast<Eigen::Index>(pos + j - 1)).data();
            double Z = 0.0, su = 0.0;
            for (int q = 0; q < Q; ++q) {
              double s = 0.0;
              for (int q2 = 0; q2 < Q; ++q2) s += D(q, q2) * w[static_cast<std::size_t>(q2)];
              u[static_cast<std::size_t>(q)] = s;
              su += s;
              Z += ap[q] * s;
            }
            auto cd = cnt.delta_block(d.observation_slot[b + j]);
            for (int q = 0; q < Q; ++q)
              for (int q2 = 0; q2 < Q; ++q2) cd(q, q2) += x / Z * ap[q] * D(q, q2) * w[static_cast<std::size_t>(q2)];
            for (int q = 0; q < Q; ++q) v[static_cast<std::size_t>(q)] = u[static_cast<std::size_t>(q)] / su;
          }
        }
      }
    }
  }
  return counts[0].lambda * std::exp(ref);
}

}  // namespace

// `bench_learning 3` runs section 3 (the E-step) only.
int main(int argc, char** argv) {
  const bool only_e_step = argc > 1 && std::strcmp(argv[1], "3") == 0;
  if (argc > 1 && std::strcmp(argv[1], "5") == 0) {  // the mcem iteration only
    bench_mcem();
    return 0;
  }
  std::printf("bench_learning (synthetic: 4 agents, 200 observations, 7 macro-actions)\n\n");

  const Dataset big = synthetic_dataset(sar_like(15, 1), 8000);
  if (!only_e_step) {
    // 1. PoEM iteration time against K.
    std::printf("1. PoEM iteration time vs K (|Q| = 3, 15 decisions per agent, 1 thread)\n");
    double per_episode_first = 0.0;
    for (std::size_t K : {1000u, 2000u, 4000u, 8000u}) {
      const LearningData d = prepare(slice(big, 0, K));
      engine::RandomStream s(1, {K});
      const JointController start = sample_joint_controller(d.shapes(std::vector<int>{3}), s);
      PoemConfig config;
      config.tolerance = 0.0;
      config.max_iterations = 10;
      PoemResult r;
      const double t = best_of(3, [&] { r = run_poem(d, start, config); });
      const double per_iteration = t / static_cast<double>(r.log_objective.size());
      const double per_episode = per_iteration / static_cast<double>(K);
      if (per_episode_first == 0.0) per_episode_first = per_episode;
      std::printf("   K = %5zu: %8.3f ms per iteration, %6.3f us per episode (x%.2f of K = 1000)\n", K,
                  per_iteration * 1e3, per_episode * 1e6, per_episode / per_episode_first);
    }

    // 2. Combined backward message vs one backward pass per sub-episode.
    std::printf("\n2. combined backward message vs per-sub-episode backward passes (|Q| = 3, 1 thread)\n");
    for (int J : {15, 60, 200}) {
      const LearningData d = prepare(synthetic_dataset(sar_like(J, 2), J >= 200 ? 50 : 200));
      engine::RandomStream s(2, {static_cast<std::uint64_t>(J)});
      const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{3}), s);
      EStep e_step(d, d.shapes(std::vector<int>{3}), 1);
      engine::ThreadPool pool(1);
      RowMatrix combined, naive;
      const double t_combined = best_of(3, [&] {
        const ExpectedCounts& r = e_step.run(jc, pool);
        combined = r.agents[0].lambda * std::exp(r.log_scale);
      });
      const double t_naive = best_of(1, [&] { naive = per_sub_episode_lambda(d, jc); });
      const double diff = (combined - naive).cwiseAbs().maxCoeff() / naive.cwiseAbs().maxCoeff();
      std::printf("   J = %3d decisions per agent: combined %8.3f ms, per-sub-episode %9.3f ms, ratio %6.1fx "
                  "(max rel. count difference %.1e)\n",
                  J, t_combined * 1e3, t_naive * 1e3, t_naive / t_combined, diff);
    }

  }

  // 3. E-step GFLOP/s at |Q| = 10.
  std::printf("\n3. E-step throughput at |Q| = 10 (K = 2000, 15 decisions per agent)\n");
  {
    const LearningData d = prepare(slice(big, 0, 2000));
    engine::RandomStream s(3, {});
    const JointController jc = sample_joint_controller(d.shapes(std::vector<int>{10}), s);
    for (unsigned threads : {1u, 2u}) {
      EStep e_step(d, d.shapes(std::vector<int>{10}), 8);
      engine::ThreadPool pool(threads);
      // Warm-up: the first E-steps touch fresh memory and run before the clock has ramped up.
      for (int i = 0; i < 3; ++i) e_step.run(jc, pool);
      // Best and median of 11 (the median says how much the machine's other load moved it).
      std::vector<double> wall(11);
      for (double& t : wall) t = seconds([&] { e_step.run(jc, pool); });
      std::sort(wall.begin(), wall.end());
      std::printf("   %u thread(s): %8.3f ms per E-step, %.2f GFLOP/s wall time (best of 11; median %.2f) (%.3g flop per "
                  "E-step)\n",
                  threads, wall[0] * 1e3, e_step.flops() / wall[0] * 1e-9, e_step.flops() / wall[5] * 1e-9,
                  e_step.flops());
      if (threads == 1) {  // the pool of 1 runs on this thread, so its CPU time is the E-step's
        std::vector<double> cpu(11);
        for (double& t : cpu) t = thread_cpu_seconds([&] { e_step.run(jc, pool); });
        std::sort(cpu.begin(), cpu.end());
        std::printf("   1 thread, thread CPU time: %8.3f ms per E-step, %.2f GFLOP/s (best of 11; median %.2f)\n",
                    cpu[0] * 1e3, e_step.flops() / cpu[0] * 1e-9, e_step.flops() / cpu[5] * 1e-9);
      }
    }
  }
  if (only_e_step) return 0;

  // 4. iSEM speed-up from 1 to 2 threads.
  double reference_speedup = 1.0;
  std::printf("\n4. iSEM speed-up (M = 4, T_max = 1, |Q| = 3, 10 PoEM iterations per slot, K = 2000)\n");
  // Beside it, the speed-up of a trivially parallel loop now
  // (on a shared machine the reference shows how much of the second core is actually free).
  {
    double reference[2] = {0.0, 0.0};
    for (unsigned threads : {1u, 2u}) {
      engine::ThreadPool pool(threads);
      std::vector<double> out(4);
      reference[threads - 1] = best_of(3, [&] {
        pool.parallel_for(4, [&](std::size_t i) {
          double x = 0.0;
          for (int k = 0; k < 20'000'000; ++k) x += std::sqrt(static_cast<double>(k) + static_cast<double>(i));
          out[i] = x;
        });
      });
    }
    reference_speedup = reference[0] / reference[1];
    std::printf("   (reference: a trivially parallel loop speeds up x%.2f from 1 to 2 threads right now)\n",
                reference_speedup);
  }
  {
    const LearningData train = prepare(slice(big, 0, 2000));
    const LearningData eval = prepare(slice(big, 2000, 2500));
    IsemConfig config;
    config.slots = 4;
    config.max_iterations = 1;
    config.poem.tolerance = 0.0;
    config.poem.max_iterations = 10;
    const std::vector<int> nodes{3};
    double t1 = 0.0;
    for (unsigned threads : {1u, 2u}) {
      engine::ThreadPool pool(threads);
      const double t = best_of(3, [&] { run_isem(train, eval, nodes, config, pool); });
      if (threads == 1) t1 = t;
      std::printf("   %u thread(s): %8.3f ms (speed-up x%.2f; %.0f%% of the reference speed-up)\n", threads, t * 1e3,
                  t1 / t, 100.0 * (t1 / t) / (threads == 1 ? 1.0 : reference_speedup));
    }
  }
  bench_mcem();
  return 0;
}
