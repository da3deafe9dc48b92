#pragma once
// The macro-actions a robot type can offer. Their meaning is the same for every type (the
// simulator executes them); a type chooses which it offers, in which index order, and may
// narrow their initiation sets.
#include <cstdint>
#include <string>

namespace models {

enum class MacroKind : std::uint8_t {
  go_to_muster,  // go to the muster; a carried victim disembarks there (drop-off)
  pick_up,       // go to the nearest victim needing help at the current site and pick it up
  go_to_site,    // go into site `site`
};

struct MacroAction {
  MacroKind kind = MacroKind::go_to_site;
  int site = 0;  // target site for go_to_site; the muster (0) for go_to_muster; unused for pick_up
};

inline std::string macro_action_name(const MacroAction& m) {
  switch (m.kind) {
    case MacroKind::go_to_muster: return "GoToMuster";
    case MacroKind::pick_up: return "PickUp";
    case MacroKind::go_to_site: return "GoToSite(" + std::to_string(m.site) + ")";
  }
  return "?";
}

}  // namespace models
