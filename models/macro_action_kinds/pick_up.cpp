// The paper's PickUp: go to the nearest live victim of the current site that nobody carries
// or is picking up, and pick it up (within the type's pick-up distance, then stationary for
// its pick-up duration). When another robot claims or takes that victim first, it looks for
// another; with none left it ends (no_victim). Finding none at the start, it idles for one
// primitive step first.
#include "models/macro_action_kind_registry.hpp"
#include "models/macro_action_kinds/steps.hpp"
#include "models/robot_type.hpp"

namespace models {

namespace {

enum Stage : int { going = 0, picking = 1, idling = 2 };
constexpr PickUpStages stages{going, picking, idling};

class PickUp final : public MacroActionKind {
 public:
  PickUp() : MacroActionKind("pick_up") {}
  std::string label(int) const override { return "PickUp"; }
  // Carriers holding fewer than their capacity (so: not holding, for the paper's UGV), at a
  // victim site whose observed state is 1 or 2.
  bool initiable(const Observation& o, const RobotType& type, int) const override {
    return o.self_state < type.traits().carry_capacity && o.location != 0 && o.location_state >= 1;
  }
  void start(MacroActionContext& c) const override {
    c.state().site = c.observation().location;
    start_pickup(c, c.state().site, stages);  // nothing to pick up: idles, then ends (no_victim)
  }
  void on_goal(MacroActionContext& c) const override { begin_pickup(c, picking); }
  void on_timer(MacroActionContext& c, int tag) const override {
    if (tag == idling) {
      c.end(EndReason::no_victim);
      return;
    }
    const int v = complete_pickup(c);
    c.end(EndReason::picked_up);
    c.victim_gone(v);
  }
  void on_victim_claimed(MacroActionContext& c, int victim) const override {
    if (c.moving() && c.state().victim == victim) retarget(c);
  }
  void on_victim_gone(MacroActionContext& c, int victim) const override {
    if (c.state().victim == victim && (c.moving() || c.state().claimed_victim == victim)) retarget(c);
  }

 private:
  static void retarget(MacroActionContext& c) {
    c.cancel_wait();
    c.state().claimed_victim = -1;  // not picking up while it chooses
    const int next = nearest_free_victim(c, c.state().site);
    if (next < 0) {
      c.end(EndReason::no_victim);
    } else {
      go_for_victim(c, next, going, picking);
    }
  }
};

const MacroActionRegistrar pick_up{std::make_shared<PickUp>()};

}  // namespace

}  // namespace models
