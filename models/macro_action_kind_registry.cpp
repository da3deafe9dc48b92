#include "models/macro_action_kind_registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace models {

MacroActionRegistry& MacroActionRegistry::instance() {
  static MacroActionRegistry registry;
  return registry;
}

void MacroActionRegistry::add(std::shared_ptr<const MacroActionKind> kind) {
  if (!kind) throw std::logic_error("MacroActionRegistry: null kind");
  if (find(kind->id())) throw std::logic_error("MacroActionRegistry: macro-action '" + kind->id() + "' is registered twice");
  kinds_.push_back(std::move(kind));
}

const MacroActionKind* MacroActionRegistry::find(const std::string& id) const {
  for (const auto& k : kinds_)
    if (k->id() == id) return k.get();
  return nullptr;
}

std::vector<std::string> MacroActionRegistry::ids() const {
  std::vector<std::string> out;
  for (const auto& k : kinds_) out.push_back(k->id());
  std::sort(out.begin(), out.end());
  return out;
}

MacroAction make_macro_action(const std::string& id, int parameter) {
  const MacroActionKind* kind = MacroActionRegistry::instance().find(id);
  if (!kind) throw std::logic_error("no macro-action '" + id + "' is registered");
  return MacroAction{kind, parameter};
}

}  // namespace models
