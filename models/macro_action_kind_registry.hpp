#pragma once
// The registry of macro-action kinds, beside the robot types' (robot_registry.hpp). A kind's
// source file (models/macro_action_kinds/<id>.cpp for the built-in ones, picked up by the build
// without any other edit, or a robot type's own file) registers it under its id with a
// MacroActionRegistrar at static-initialisation time; robot types look kinds up by id when
// they list their macro-actions. Registration happens before main(); lookups afterwards are
// read-only, hence thread-safe.
// What it implements is defined in docs/sar-domain.md ("Macro-actions and initiation sets").
#include <memory>
#include <string>
#include <vector>

#include "models/macro_action_kind.hpp"

namespace models {

class MacroActionRegistry {
 public:
  static MacroActionRegistry& instance();
  // Throws std::logic_error when the id is already registered.
  void add(std::shared_ptr<const MacroActionKind> kind);
  // nullptr when unknown.
  const MacroActionKind* find(const std::string& id) const;
  std::vector<std::string> ids() const;  // sorted

 private:
  MacroActionRegistry() = default;
  std::vector<std::shared_ptr<const MacroActionKind>> kinds_;
};

struct MacroActionRegistrar {
  explicit MacroActionRegistrar(std::shared_ptr<const MacroActionKind> kind) {
    MacroActionRegistry::instance().add(std::move(kind));
  }
};

// The registered kind `id` with its parameter; throws std::logic_error when `id` is unknown.
MacroAction make_macro_action(const std::string& id, int parameter = 0);

}  // namespace models
