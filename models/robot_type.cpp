#include "models/robot_type.hpp"

#include <stdexcept>

#include "models/macro_action_kind_registry.hpp"

namespace models {

RobotType::RobotType(std::string name, std::string model, const RobotTraits& traits,
                     std::vector<MacroAction> macro_actions)
    : name_(std::move(name)), model_(std::move(model)), traits_(traits), macro_actions_(std::move(macro_actions)) {
  if (macro_actions_.empty()) throw std::invalid_argument("RobotType: a type needs at least one macro-action");
  for (const MacroAction& a : macro_actions_)
    if (!a.kind) throw std::invalid_argument("RobotType: a macro-action without a kind");
}

void RobotType::initiation_mask(const Observation& o, std::span<bool> mask) const {
  for (std::size_t m = 0; m < macro_actions_.size(); ++m) {
    const MacroAction& a = macro_actions_[m];
    mask[m] = a.kind->initiable(o, *this, a.parameter);
  }
}

int RobotType::sense(const SiteCensus& c) const {
  if (c.needing_help == 0) return 0;
  if (!traits_.senses_health) return 1;
  return c.critical > 0 ? 2 : 1;
}

bool RobotType::reachable(const Vec2&, const Vec2&) const { return true; }

std::vector<MacroAction> carrier_macro_actions(int site_count) {
  std::vector<MacroAction> out{make_macro_action("go_to_muster"), make_macro_action("pick_up")};
  for (int i = 1; i < site_count; ++i) out.push_back(make_macro_action("go_to_site", i));
  return out;
}

std::vector<MacroAction> observer_macro_actions(int site_count) {
  std::vector<MacroAction> out{make_macro_action("go_to_muster")};
  for (int i = 1; i < site_count; ++i) out.push_back(make_macro_action("go_to_site", i));
  return out;
}

}  // namespace models
