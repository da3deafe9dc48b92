#pragma once
// Records one episode in full as self-describing JSON (schema: models/trace_format.md):
// world, sites, walls, robot types and robots, victims, the poses and loads at every control
// tick with every victim's status, and every discrete event. Byte-identical for the same
// scenario, seed and episode.
// What it implements is defined in docs/sar-domain.md.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "models/simulator.hpp"

namespace models {

class TraceRecorder final : public EpisodeObserver {
 public:
  void begin(const Scenario& scenario, std::uint64_t seed, std::uint64_t episode,
             std::span<const Victim> victims) override;
  void step(double time, bool control_tick, std::span<const RobotSnapshot> robots,
            std::span<const Victim> victims) override;
  void event(const EventRecord& e) override;
  void end(const EpisodeSummary& summary) override;

  const nlohmann::json& document() const { return doc_; }
  std::string text() const;  // indented JSON
  void write(const std::string& path) const;

 private:
  const Scenario* scenario_ = nullptr;
  nlohmann::json doc_;
};

}  // namespace models
