#pragma once
// The UGV: a Dubins car driven by the motion library's UgvNavigator (shortest path around
// walls, ORCA among ground robots and walls, deterministic deadlock escape from the robot's
// own stream, Dubins tracking). Carries victims; senses victims and their health at a site.
// Registered as model "ugv".
//
// Reusable by a type of your own with the same dynamics: read_ugv_params() reads a "ugv"
// entry's keys, UgvType's second constructor takes your model name and macro-actions, and
// its make_body() gives the UGV's body (README, "Adding a robot type"). A variant with only
// other numbers needs no code at all: a second robot_types entry with "model": "ugv".
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UGV motion, process
// noise).
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>

#include "engine/json_input.hpp"
#include "models/motion/dubins_car.hpp"
#include "models/motion/path_planner.hpp"
#include "models/motion/ugv_navigator.hpp"
#include "models/robot_type.hpp"

namespace models {

struct UgvParams {
  RobotTraits traits;
  motion::UgvNavigatorParams navigator;
  double speed_noise = 0.1;          // achievable speed scaled by U(1 - noise, 1) per control period
  double planner_clearance = 0.35;   // path planning keeps the centre this far from walls
  double planner_resolution = 0.1;
};

// Reads every key of a "ugv" robot_types entry but "model" (radius, senses_health,
// carry_capacity, control_period, max_speed, min_turning_radius, speed_noise,
// pickup_distance, pickup_duration, dropoff_duration, orca, navigation, planner; optional
// expert_when_partly_loaded; the traits among them through read_robot_traits, robot_traits.hpp)
// through the strict reader, without calling p.finish(): a type built on the UGV reads its own
// keys from the same block, then calls p.finish().
UgvParams read_ugv_params(const engine::JsonObject& p);

class UgvType : public RobotType {
 public:
  // The paper's UGV (model "ugv"): the carrier's macro-actions, or the observer's with
  // carry_capacity 0.
  UgvType(const std::string& name, const UgvParams& params, const TypeBuildContext& context);
  // A type of model `model` on the UGV's dynamics, sensing and path planning, offering
  // `macro_actions` (in index order).
  UgvType(const std::string& name, const std::string& model, const UgvParams& params, const TypeBuildContext& context,
          std::vector<MacroAction> macro_actions);
  const UgvParams& params() const { return params_; }
  // nullptr in a world without walls (open space).
  const motion::PathPlanner* planner() const { return planner_ ? &*planner_ : nullptr; }
  bool reachable(const Vec2& from, const Vec2& to) const override;
  std::unique_ptr<RobotBody> make_body() const override;

 private:
  UgvParams params_;
  std::optional<motion::PathPlanner> planner_;
};

class UgvBody final : public RobotBody {
 public:
  explicit UgvBody(const UgvType& type);
  using RobotBody::heading;
  using RobotBody::position;
  using RobotBody::velocity;
  const engine::ContinuousSystem& system() const override { return car_; }
  void reset(const Pose& start) override;
  Vec2 position(std::span<const double> x) const override { return {x[0], x[1]}; }
  double heading(std::span<const double> x) const override { return x[2]; }
  // speed * (cos h, sin h), as DubinsCar::velocity, with the last heading's cosine and sine
  // kept: a control tick asks for the same state's velocity more than once.
  Vec2 velocity(std::span<const double> x) const override { return car_.control().speed * unit_heading(x[2]); }
  void set_goal(const Vec2& goal) override { navigator_.set_goal(goal); }
  void clear_goal() override { navigator_.clear_goal(); }
  void prepare_control(const ControlInputs& in, engine::RandomStream& stream) override;
  void apply_control() override;
  // [speed, turn rate]
  std::span<const double> held_input() const override { return input_; }
  const motion::DubinsControl& control() const { return car_.control(); }
  const motion::UgvNavigator& navigator() const { return navigator_; }
  const UgvType& type() const { return *type_; }

 private:
  const UgvType* type_;
  motion::DubinsCar car_;
  motion::UgvNavigator navigator_;
  motion::DubinsControl pending_;
  double input_[2] = {0.0, 0.0};
  const Vec2& unit_heading(double heading) const {
    if (std::bit_cast<std::uint64_t>(heading) != cached_heading_bits_ || !cached_) {
      cached_unit_ = Vec2(std::cos(heading), std::sin(heading));
      cached_heading_bits_ = std::bit_cast<std::uint64_t>(heading);
      cached_ = true;
    }
    return cached_unit_;
  }
  mutable bool cached_ = false;
  mutable std::uint64_t cached_heading_bits_ = 0;
  mutable Vec2 cached_unit_ = Vec2::Zero();
};

}  // namespace models
