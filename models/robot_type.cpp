#include "models/robot_type.hpp"

#include <stdexcept>

namespace models {

RobotType::RobotType(std::string name, std::string model, const RobotTraits& traits,
                     std::vector<MacroAction> macro_actions)
    : name_(std::move(name)), model_(std::move(model)), traits_(traits), macro_actions_(std::move(macro_actions)) {
  if (macro_actions_.empty()) throw std::invalid_argument("RobotType: a type needs at least one macro-action");
}

void RobotType::initiation_mask(const Observation& o, std::span<bool> mask) const {
  const bool carrier = traits_.carry_capacity > 0;
  for (std::size_t m = 0; m < macro_actions_.size(); ++m) {
    const MacroAction& a = macro_actions_[m];
    switch (a.kind) {
      case MacroKind::go_to_muster: mask[m] = carrier ? o.self_state == 1 : o.location != 0; break;
      case MacroKind::pick_up:
        mask[m] = carrier && o.self_state == 0 && o.location != 0 && o.location_state >= 1;
        break;
      case MacroKind::go_to_site: mask[m] = a.site != o.location; break;
    }
  }
}

int RobotType::sense(const SiteCensus& c) const {
  if (c.needing_help == 0) return 0;
  if (!traits_.senses_health) return 1;
  return c.critical > 0 ? 2 : 1;
}

bool RobotType::reachable(const Vec2&, const Vec2&) const { return true; }

std::vector<MacroAction> carrier_macro_actions(int site_count) {
  std::vector<MacroAction> out{{MacroKind::go_to_muster, 0}, {MacroKind::pick_up, 0}};
  for (int i = 1; i < site_count; ++i) out.push_back({MacroKind::go_to_site, i});
  return out;
}

std::vector<MacroAction> observer_macro_actions(int site_count) {
  std::vector<MacroAction> out{{MacroKind::go_to_muster, 0}};
  for (int i = 1; i < site_count; ++i) out.push_back({MacroKind::go_to_site, i});
  return out;
}

}  // namespace models
