#include "rover.hpp"

#include <cmath>

#include "models/macro_action_kind_registry.hpp"
#include "models/macro_action_kinds/steps.hpp"
#include "models/robot_registry.hpp"

namespace rover {

using namespace models;

namespace {

// x = (px, py); input: a constant planar velocity.
class Dynamics final : public engine::ContinuousSystem {
 public:
  Vec2 velocity = Vec2::Zero();
  std::size_t dimension() const override { return 2; }
  void derivative(std::span<const double>, std::span<double> dxdt) const override {
    dxdt[0] = velocity.x();
    dxdt[1] = velocity.y();
  }
  bool has_exact_flow() const override { return true; }
  void flow(std::span<const double> x0, double dt, std::span<double> x) const override {
    x[0] = x0[0] + velocity.x() * dt;
    x[1] = x0[1] + velocity.y() * dt;
  }
};

class Body final : public RobotBody {
 public:
  explicit Body(double speed) : speed_(speed) { x_.assign(2, 0.0); }
  using RobotBody::heading;
  using RobotBody::position;
  using RobotBody::velocity;
  const engine::ContinuousSystem& system() const override { return dynamics_; }
  void reset(const Pose& start) override {
    x_ = {start.position.x(), start.position.y()};
    dynamics_.velocity = pending_ = Vec2::Zero();
    has_goal_ = false;
  }
  Vec2 position(std::span<const double> x) const override { return {x[0], x[1]}; }
  double heading(std::span<const double>) const override {
    return std::atan2(dynamics_.velocity.y(), dynamics_.velocity.x());
  }
  Vec2 velocity(std::span<const double>) const override { return dynamics_.velocity; }
  void set_goal(const Vec2& goal) override {
    goal_ = goal;
    has_goal_ = true;
  }
  void clear_goal() override { has_goal_ = false; }
  void prepare_control(const ControlInputs& in, engine::RandomStream&) override {
    pending_ = Vec2::Zero();
    if (!has_goal_) return;
    const Vec2 d = goal_ - position();
    const double n = d.norm();
    if (n > 1e-9) pending_ = d / n * std::min(speed_, n / in.period);
  }
  void apply_control() override {
    dynamics_.velocity = pending_;
    input_[0] = pending_.x();
    input_[1] = pending_.y();
  }
  std::span<const double> held_input() const override { return input_; }

 private:
  double speed_;
  Dynamics dynamics_;
  Vec2 pending_ = Vec2::Zero(), goal_ = Vec2::Zero();
  bool has_goal_ = false;
  double input_[2] = {0.0, 0.0};
};

// "fetch": the stages of one rescue.
class Fetch final : public MacroActionKind {
 public:
  enum Stage : int { idling, going, picking, returning, dropping };
  Fetch() : MacroActionKind(kFetch) {}
  std::string label(int) const override { return "Fetch"; }
  bool initiable(const Observation& o, const RobotType& type, int) const override {
    return type.traits().carry_capacity > 0 && o.self_state == 0 && o.location == 0;
  }
  // The library's pick-up (models/macro_action_kinds/steps.hpp), from anywhere: nobody to fetch,
  // it idles one primitive step, then ends (a decision loop at one instant otherwise).
  void start(MacroActionContext& c) const override { start_pickup(c, -1, {going, picking, idling}); }
  void on_goal(MacroActionContext& c) const override {
    if (c.state().stage == going) begin_pickup(c, picking);
    else if (c.state().stage == returning) drop_off(c);
  }
  void on_timer(MacroActionContext& c, int tag) const override {
    switch (tag) {
      case idling: c.end(EndReason::no_victim); break;
      case picking: {
        const int v = complete_pickup(c);
        c.state().claimed_victim = -1;
        c.state().stage = returning;
        c.victim_gone(v);  // others going for it look elsewhere
        c.move_to_site(0);
        if (c.inside(0)) drop_off(c);
        break;
      }
      case dropping:
        c.deliver_carried();
        c.end(EndReason::delivered);
        break;
      default: break;
    }
  }
  // Someone else got to its victim first.
  void on_victim_claimed(MacroActionContext& c, int v) const override {
    if (c.state().stage == going && c.state().victim == v) c.end(EndReason::no_victim);
  }
  void on_victim_gone(MacroActionContext& c, int v) const override {
    if ((c.state().stage == going || c.state().stage == picking) && c.state().victim == v)
      c.end(EndReason::no_victim);
  }
  void on_carried_victim_died(MacroActionContext& c, int) const override {
    if (c.carrying().empty()) c.end(EndReason::victim_died);
  }

 private:
  static void drop_off(MacroActionContext& c) {
    c.state().stage = dropping;
    begin_dropoff(c, dropping);
  }
};

const MacroActionRegistrar fetch_registrar{std::make_shared<Fetch>()};

class Type final : public RobotType {
 public:
  Type(const std::string& name, const RobotTraits& traits, int sites)
      : RobotType(name, kModel, traits, macro_actions(sites)) {}
  std::unique_ptr<RobotBody> make_body() const override { return std::make_unique<Body>(traits().max_speed); }

 private:
  static std::vector<MacroAction> macro_actions(int sites) {
    std::vector<MacroAction> out = carrier_macro_actions(sites);
    out.push_back(make_macro_action(kFetch));
    return out;
  }
};

}  // namespace

std::shared_ptr<const RobotType> make_rover_type(const std::string& name, const engine::JsonObject& p,
                                                 const TypeBuildContext& context) {
  RobotTraits t;
  t.ground = false;
  t.radius = p.number("radius", engine::Interval::positive(10.0));
  t.max_speed = p.number("speed", engine::Interval::positive(100.0));
  t.control_period = p.number("control_period", engine::Interval::positive(10.0));
  t.carry_capacity = p.integer("carry_capacity", 1, 10);
  t.senses_health = true;
  t.pickup_distance = p.number("pickup_distance", engine::Interval::positive(10.0));
  t.pickup_duration = p.number("pickup_duration", engine::Interval::non_negative(10.0));
  t.dropoff_duration = p.number("dropoff_duration", engine::Interval::non_negative(10.0));
  p.finish();
  return std::make_shared<Type>(name, t, context.site_count);
}

namespace {
const RobotTypeRegistrar rover_registrar{kModel, &make_rover_type};
}  // namespace

}  // namespace rover
