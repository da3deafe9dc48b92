// The paper's GoToSite(i) and GoToMuster. Both move into their site and end there; a
// GoToMuster that arrives holding victims first drops them off (stationary for the type's
// drop-off duration), and ends early when its carried victim dies on the way.
#include "models/macro_action_kind_registry.hpp"
#include "models/macro_action_kinds/steps.hpp"
#include "models/robot_type.hpp"

namespace models {

namespace {

class GoToSite final : public MacroActionKind {
 public:
  GoToSite() : MacroActionKind("go_to_site", "site") {}
  std::string label(int site) const override { return "GoToSite(" + std::to_string(site) + ")"; }
  bool initiable(const Observation& o, const RobotType&, int site) const override { return site != o.location; }
  void start(MacroActionContext& c) const override {
    c.move_to_site(c.parameter());
    if (c.inside(c.parameter())) c.end(EndReason::arrived);
  }
  void on_goal(MacroActionContext& c) const override { c.end(EndReason::arrived); }
};

class GoToMuster final : public MacroActionKind {
 public:
  GoToMuster() : MacroActionKind("go_to_muster") {}
  std::string label(int) const override { return "GoToMuster"; }
  // Carriers only while holding (one or more); others whenever not at the muster.
  bool initiable(const Observation& o, const RobotType& type, int) const override {
    return type.traits().carry_capacity > 0 ? o.self_state >= 1 : o.location != 0;
  }
  void start(MacroActionContext& c) const override {
    c.move_to_site(0);
    if (c.inside(0)) arrived(c);
  }
  void on_goal(MacroActionContext& c) const override { arrived(c); }
  void on_timer(MacroActionContext& c, int) const override {
    c.deliver_carried();
    c.end(EndReason::delivered);
  }
  void on_carried_victim_died(MacroActionContext& c, int) const override {
    if (c.carrying().empty()) c.end(EndReason::victim_died);
  }

 private:
  static void arrived(MacroActionContext& c) {
    if (c.carrying().empty()) {
      c.end(EndReason::arrived);
      return;
    }
    begin_dropoff(c, 0);
  }
};

const MacroActionRegistrar go_to_site{std::make_shared<GoToSite>()};
const MacroActionRegistrar go_to_muster{std::make_shared<GoToMuster>()};

}  // namespace

}  // namespace models
