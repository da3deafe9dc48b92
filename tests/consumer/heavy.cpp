#include "heavy.hpp"

#include "models/macro_action_kind_registry.hpp"
#include "models/robot_registry.hpp"
#include "models/robots/ugv.hpp"

namespace heavy {

using namespace models;

namespace {

// "wait": its parameter is the time to wait, in seconds (so its trace label is
// "wait(seconds=5)"); it is always initiable and ends with a plain completion.
class Wait final : public MacroActionKind {
 public:
  Wait() : MacroActionKind(kWait, "seconds") {}
  bool initiable(const Observation&, const RobotType&, int) const override { return true; }
  void start(MacroActionContext& c) const override {
    c.stop();
    c.wait(c.parameter(), 0);
  }
  void on_timer(MacroActionContext& c, int) const override { c.end(EndReason::completed); }
};

const MacroActionRegistrar wait_registrar{std::make_shared<Wait>()};

// The UGV's dynamics and sensing, its own model name and macro-actions.
class Type final : public UgvType {
 public:
  Type(const std::string& name, const UgvParams& params, const TypeBuildContext& context, int wait_seconds)
      : UgvType(name, kModel, params, context, macro_actions(context.site_count, wait_seconds)) {}

 private:
  static std::vector<MacroAction> macro_actions(int sites, int wait_seconds) {
    std::vector<MacroAction> out = carrier_macro_actions(sites);
    out.push_back(make_macro_action(kWait, wait_seconds));
    return out;
  }
};

}  // namespace

std::shared_ptr<const RobotType> make_heavy_type(const std::string& name, const engine::JsonObject& p,
                                                 const TypeBuildContext& context) {
  const UgvParams params = read_ugv_params(p);
  const int wait_seconds = static_cast<int>(p.integer("wait_seconds", 1, 3600));
  p.finish();
  if (params.traits.carry_capacity < 1) p.fail("carry_capacity", "expected at least 1 (a heavy robot carries)");
  return std::make_shared<Type>(name, params, context, wait_seconds);
}

namespace {
const RobotTypeRegistrar heavy_registrar{kModel, &make_heavy_type};
}  // namespace

}  // namespace heavy
