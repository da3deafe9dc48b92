#pragma once
// The registry of robot models: the one global of the models library. A robot type's source
// file (models/robots/<model>.cpp, picked up by the build without any other edit) registers a
// factory under its model name with a RobotTypeRegistrar at static-initialisation time; the
// scenario loader looks models up by the "model" field of each robot_types entry. Registration
// happens before main(); lookups afterwards are read-only, hence thread-safe.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": new robot types).
#include <memory>
#include <string>
#include <vector>

#include "engine/json_input.hpp"
#include "models/robot_type.hpp"

namespace models {

// Builds a type named `name` from its JSON parameters (the entry minus "model"); must read
// every field it knows and call params.finish(), reporting bad values with params.fail(...).
using RobotTypeFactory = std::shared_ptr<const RobotType> (*)(const std::string& name, const engine::JsonObject& params,
                                                              const TypeBuildContext& context);

class RobotTypeRegistry {
 public:
  static RobotTypeRegistry& instance();
  // Throws std::logic_error when the model is already registered.
  void add(const std::string& model, RobotTypeFactory factory);
  // nullptr when unknown.
  RobotTypeFactory find(const std::string& model) const;
  std::vector<std::string> models() const;  // sorted

 private:
  RobotTypeRegistry() = default;
  std::vector<std::pair<std::string, RobotTypeFactory>> entries_;
};

struct RobotTypeRegistrar {
  RobotTypeRegistrar(const char* model, RobotTypeFactory factory) {
    RobotTypeRegistry::instance().add(model, factory);
  }
};

}  // namespace models
