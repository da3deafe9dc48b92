#pragma once
// Victims: placed at random in the victim sites (respecting capacities), each at a distinct
// grid-cell centre of its site, with a random initial health that decays linearly until it is
// delivered to the muster (health 1, no more decay). Death is at the exactly computable time
// initial_health / decay_rate.
// What it implements is defined in docs/sar-domain.md ("World and victims").
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/random_stream.hpp"
#include "models/scenario.hpp"
#include "models/victim_status.hpp"

namespace models {

struct Victim {
  Vec2 position = Vec2::Zero();  // where it waits (while carried it moves with its carrier)
  int site = 0;
  double initial_health = 1.0;
  double decay_rate = 0.01;
  VictimStatus status = VictimStatus::waiting;
  int carrier = -1;              // robot index while carried
  bool critical = false;         // health below the critical level (set by its scheduled event)
  double end_time = std::numeric_limits<double>::infinity();  // delivery or death time

  double death_time() const { return initial_health / decay_rate; }
  // When health falls below `level` (0 if it starts below it).
  double critical_time(double level) const { return std::max(0.0, (initial_health - level) / decay_rate); }
  double health(double t) const;
  // Live, not carried, not delivered.
  bool needs_help() const { return status == VictimStatus::waiting; }
  bool in_play() const { return status == VictimStatus::waiting || status == VictimStatus::carried; }
};

// Fills `out` (reusing its storage). Each victim goes to a uniformly drawn free capacity slot
// (so sites are chosen in proportion to their remaining capacity), then to a uniformly drawn
// unused cell of that site; health is uniform in [initial_health_min, initial_health_max).
void place_victims(const Scenario& scenario, engine::RandomStream& stream, std::vector<Victim>& out);
// Same, with caller-owned scratch (the simulator's, so that an episode's start allocates nothing).
struct VictimPlacementScratch {
  std::vector<int> used;
  std::vector<std::vector<bool>> cell_used;
};
void place_victims(const Scenario& scenario, engine::RandomStream& stream, std::vector<Victim>& out,
                   VictimPlacementScratch& scratch);

}  // namespace models
