#include "models/victims.hpp"

#include <algorithm>

namespace models {

double Victim::health(double t) const {
  if (status == VictimStatus::delivered) return 1.0;
  if (status == VictimStatus::dead) return 0.0;
  return std::max(0.0, initial_health - decay_rate * t);
}

void place_victims(const Scenario& s, engine::RandomStream& stream, std::vector<Victim>& out) {
  VictimPlacementScratch scratch;
  place_victims(s, stream, out, scratch);
}

void place_victims(const Scenario& s, engine::RandomStream& stream, std::vector<Victim>& out,
                   VictimPlacementScratch& scratch) {
  out.clear();
  const std::size_t n_sites = s.sites.size();
  // used[i] = victims placed at site i; cell_used[i] bit per cell (sites hold few cells).
  std::vector<int>& used = scratch.used;
  used.assign(n_sites, 0);
  std::vector<std::vector<bool>>& cell_used = scratch.cell_used;
  cell_used.resize(n_sites);
  for (std::size_t i = 0; i < n_sites; ++i) cell_used[i].assign(s.sites[i].cells.size(), false);
  int free_slots = 0;
  for (const Site& site : s.sites) free_slots += site.capacity;

  for (int k = 0; k < s.victims.count; ++k) {
    int slot = stream.uniform_int(0, free_slots - 1);
    std::size_t site = 0;
    for (; site < n_sites; ++site) {
      const int left = s.sites[site].capacity - used[site];
      if (slot < left) break;
      slot -= left;
    }
    const int free_cells = static_cast<int>(std::count(cell_used[site].begin(), cell_used[site].end(), false));
    int c = stream.uniform_int(0, free_cells - 1);
    std::size_t cell = 0;
    for (; cell < cell_used[site].size(); ++cell) {
      if (cell_used[site][cell]) continue;
      if (c == 0) break;
      --c;
    }
    cell_used[site][cell] = true;
    ++used[site];
    --free_slots;

    Victim v;
    v.position = s.sites[site].cells[cell];
    v.site = static_cast<int>(site);
    v.initial_health = s.victims.initial_health_min < s.victims.initial_health_max
                           ? stream.uniform(s.victims.initial_health_min, s.victims.initial_health_max)
                           : s.victims.initial_health_min;
    v.decay_rate = s.victims.decay_rate;
    out.push_back(v);
  }
}

}  // namespace models
