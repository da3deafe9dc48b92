#pragma once
// The UAV: a quadrotor linearised about hover (motion::NearHoverQuadrotor) flown to waypoints
// by the cascaded PD controller (motion::waypoint_control). Flies over walls, collides with
// nothing, cannot carry; over a site it sees where victims are but not their health.
// Registered as model "uav". Reusable like the UGV (ugv.hpp): read_uav_params(), UavType's
// second constructor and its body.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UAV motion).
#include "engine/json_input.hpp"
#include "models/motion/quadrotor.hpp"
#include "models/robot_type.hpp"

namespace models {

struct UavParams {
  RobotTraits traits;
  motion::QuadrotorParams quadrotor;
};

// Reads every key of a "uav" robot_types entry but "model" (radius, senses_health,
// control_period, max_speed, gravity, attitude_time_constant, max_tilt, position_gain,
// braking_acceleration, velocity_gain, tilt_damping; the traits among them through
// read_robot_traits, robot_traits.hpp) without calling p.finish().
UavParams read_uav_params(const engine::JsonObject& p);

class UavType : public RobotType {
 public:
  // The paper's UAV (model "uav"): the observer's macro-actions.
  UavType(const std::string& name, const UavParams& params, const TypeBuildContext& context);
  // A type of model `model` on the UAV's dynamics and sensing, offering `macro_actions`.
  UavType(const std::string& name, const std::string& model, const UavParams& params, const TypeBuildContext& context,
          std::vector<MacroAction> macro_actions);
  const UavParams& params() const { return params_; }
  std::unique_ptr<RobotBody> make_body() const override;

 private:
  UavParams params_;
};

class UavBody final : public RobotBody {
 public:
  explicit UavBody(const UavType& type);
  using RobotBody::heading;
  using RobotBody::position;
  using RobotBody::velocity;
  const engine::ContinuousSystem& system() const override { return quad_; }
  void reset(const Pose& start) override;
  Vec2 position(std::span<const double> x) const override { return {x[motion::quad_x], x[motion::quad_y]}; }
  double heading(std::span<const double> x) const override;
  Vec2 velocity(std::span<const double> x) const override { return {x[motion::quad_vx], x[motion::quad_vy]}; }
  void set_goal(const Vec2& goal) override {
    waypoint_ = goal;
    hover_ = false;
  }
  // Hover where it is at the next control tick.
  void clear_goal() override { hover_ = true; }
  void prepare_control(const ControlInputs& in, engine::RandomStream& stream) override;
  void apply_control() override;
  // [commanded pitch, commanded roll]
  std::span<const double> held_input() const override { return input_; }

 private:
  motion::NearHoverQuadrotor quad_;
  Vec2 waypoint_ = Vec2::Zero();
  bool hover_ = true;
  double start_heading_ = 0.0;
  motion::QuadrotorCommand pending_;
  double input_[2] = {0.0, 0.0};
};

}  // namespace models
