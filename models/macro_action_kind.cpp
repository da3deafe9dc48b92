#include "models/macro_action_kind.hpp"

namespace models {

std::string MacroActionKind::label(int parameter) const {
  if (parameter_name_.empty()) return id_;
  return id_ + "(" + parameter_name_ + "=" + std::to_string(parameter) + ")";
}

}  // namespace models
