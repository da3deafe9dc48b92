#pragma once
// The domain-free environment contract of the learners that simulate (docs/learning.md,
// "Collecting with a controller", "mcem"): something that runs a joint controller and returns
// the episodes as a dataset. The SAR simulator and the .dpomdp simulator both provide one
// (experiments/sar_episode_source.hpp, experiments/dpomdp/dpomdp_episode_source.hpp).
// Learners see datasets and controllers only, never robots.
#include <cstddef>
#include <cstdint>
#include <functional>

#include "engine/decision_log.hpp"
#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/dataset.hpp"

namespace learning {

// An environment that can run a joint controller: the SAR simulator and the .dpomdp simulator
// both provide one (experiments/). Domain-free: learners see datasets and controllers only.
class EpisodeSource {
 public:
  virtual ~EpisodeSource() = default;
  // The header every run's dataset carries (scenario name and hash, agents with their initiation sets, gamma).
  virtual DatasetHeader header() const = 0;
  // Episodes 0 .. count-1 of master seed `seed` under the executed `controller` (rows projected onto
  // the initiation sets), each decision with probability `epsilon` a uniformly random valid macro-action;
  // each decision's recorded probability is the behaviour's with the nodes summed out
  // (learning/controller_executor.hpp). The header names the controller's fingerprint and epsilon.
  // The same (controller, epsilon, seed, count) gives the same dataset bit for bit whatever the pool size.
  virtual Dataset run(const JointController& controller, double epsilon, std::uint64_t seed, std::size_t count,
                      engine::ThreadPool& pool) const = 0;
};

// The discounted return of one episode, sum over its rewards of gamma^t r.
double discounted_return(const engine::EpisodeLog& episode, double gamma);

// Mean discounted return of a dataset's episodes (sum over rewards of gamma^t r), and its standard error.
struct ReturnStatistic {
  double mean = 0.0;
  double se = 0.0;  // sample sd (n - 1) / sqrt(n); 0 when n <= 1
  std::size_t episodes = 0;
};
ReturnStatistic mean_return(const Dataset& dataset);

// A rollout score from an environment: the mean discounted return of `episodes` episodes of the
// controller at epsilon = 0 from master seed `seed` (iSEM's selection by rollouts). The source and
// the pool must outlive the function.
std::function<double(const JointController&, std::uint64_t, std::size_t)> rollout_mean_return(
    const EpisodeSource& source, engine::ThreadPool& pool);

}  // namespace learning
