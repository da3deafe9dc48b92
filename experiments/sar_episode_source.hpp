#pragma once
// The SAR simulator as a learning::EpisodeSource: runs a joint controller (epsilon-mixed) in a
// scenario and returns the episodes as a dataset (experiments/data_collection.hpp), the dataset
// `macdec collect --controller` writes.
#include <memory>
#include <string>

#include "experiments/controller_fingerprint.hpp"
#include "learning/episode_source.hpp"
#include "models/scenario.hpp"

namespace experiments {

class SarEpisodeSource final : public learning::EpisodeSource {
 public:
  // `scenario_hash` as experiments::scenario_hash gives it for the scenario's file. Refuses a
  // scenario without victims (require_victims).
  SarEpisodeSource(models::Scenario scenario, std::string scenario_hash);
  learning::DatasetHeader header() const override { return header_; }
  // Episode k draws from the simulator's streams of (seed, k) (models/policy.hpp); the
  // controller of robot n from policy_stream(k, n) and its exploration from policy_stream(k, n, 1).
  // Throws std::invalid_argument when the controller does not fit the scenario's robots.
  learning::Dataset run(const learning::JointController& controller, double epsilon, std::uint64_t seed,
                        std::size_t count, engine::ThreadPool& pool) const override;
  const models::Scenario& scenario() const { return *scenario_; }

 private:
  std::shared_ptr<const models::Scenario> scenario_;
  std::string hash_;
  learning::DatasetHeader header_;
};

}  // namespace experiments
