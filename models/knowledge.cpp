#include "models/knowledge.hpp"

namespace models {

void Knowledge::reset(int sites) { reports_.assign(static_cast<std::size_t>(sites), SiteReport{}); }

void Knowledge::sense(int site, int state, double t) {
  SiteReport& r = reports_[static_cast<std::size_t>(site)];
  r.state = state;
  r.observed = t;
  r.fresh = true;
}

int Knowledge::merge_from(const Knowledge& other) {
  int taken = 0;
  for (std::size_t i = 0; i < reports_.size(); ++i) {
    const SiteReport& theirs = other.reports_[i];
    SiteReport& mine = reports_[i];
    if (theirs.observed > mine.observed) {
      mine.state = theirs.state;
      mine.observed = theirs.observed;
      mine.fresh = true;
      ++taken;
    }
  }
  return taken;
}

int Knowledge::second_location(int location) const {
  int best = -1;
  for (std::size_t i = 0; i < reports_.size(); ++i) {
    const SiteReport& r = reports_[i];
    if (!r.fresh || static_cast<int>(i) == location) continue;
    if (best < 0) {
      best = static_cast<int>(i);
      continue;
    }
    const SiteReport& b = reports_[static_cast<std::size_t>(best)];
    if (r.state > b.state || (r.state == b.state && r.observed > b.observed)) best = static_cast<int>(i);
  }
  return best;
}

void Knowledge::clear_fresh() {
  for (SiteReport& r : reports_) r.fresh = false;
}

}  // namespace models
