#include "models/robot_registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace models {

RobotTypeRegistry& RobotTypeRegistry::instance() {
  static RobotTypeRegistry registry;
  return registry;
}

void RobotTypeRegistry::add(const std::string& model, RobotTypeFactory factory) {
  if (find(model)) throw std::logic_error("RobotTypeRegistry: model '" + model + "' is registered twice");
  entries_.emplace_back(model, factory);
}

RobotTypeFactory RobotTypeRegistry::find(const std::string& model) const {
  for (const auto& [name, factory] : entries_)
    if (name == model) return factory;
  return nullptr;
}

std::vector<std::string> RobotTypeRegistry::models() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.first);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace models
