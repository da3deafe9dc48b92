#pragma once
// What one robot knows about the sites: the newest report per site (state, time observed),
// from its own sensing or received by communication, and which reports are new since its last
// decision. The observation's second location is chosen from the new ones.
// What it implements is defined in docs/sar-domain.md ("Observations": the second location;
// "Communication").
#include <limits>
#include <vector>

namespace models {

struct SiteReport {
  int state = 0;
  double observed = -std::numeric_limits<double>::infinity();  // -inf: never observed
  bool fresh = false;  // received or sensed since the last decision
};

class Knowledge {
 public:
  void reset(int sites);
  // Own sensing at time t.
  void sense(int site, int state, double t);
  // Keeps the newer report per site from `other`; returns how many were taken.
  int merge_from(const Knowledge& other);
  const SiteReport& report(int site) const { return reports_[static_cast<std::size_t>(site)]; }
  // The most urgent fresh report other than `location` (state 2 > 1 > 0, ties: most recently
  // observed, then the lower site index); -1 when there is none.
  int second_location(int location) const;
  // Called at a decision: nothing is fresh any more.
  void clear_fresh();
  int size() const { return static_cast<int>(reports_.size()); }

 private:
  std::vector<SiteReport> reports_;
};

}  // namespace models
