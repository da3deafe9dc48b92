#pragma once
// A .dpomdp problem's simulator as a learning::EpisodeSource (docs/dpomdp.md): episodes of
// `horizon` steps of a joint controller, epsilon-mixed, as collect_dataset with the policy
// "controller" records them.
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "learning/episode_source.hpp"

namespace experiments::dpomdp {

class DpomdpEpisodeSource final : public learning::EpisodeSource {
 public:
  // The model must outlive the source. horizon >= 1, discount in (0, 1] (std::invalid_argument).
  DpomdpEpisodeSource(const Model& model, int horizon, double discount);
  learning::DatasetHeader header() const override;
  // Episode k: world (seed, {k, 0}), agent n (seed, {k, 1, n}), its exploration (seed, {k, 2, n}).
  // The dataset's returns are gamma * sum_t gamma^t r_t (rewards at time t + 1, docs/dpomdp.md).
  learning::Dataset run(const learning::JointController& controller, double epsilon, std::uint64_t seed,
                        std::size_t count, engine::ThreadPool& pool) const override;

 private:
  const Model* model_;
  int horizon_;
  double discount_;
};

}  // namespace experiments::dpomdp
