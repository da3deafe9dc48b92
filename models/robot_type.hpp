#pragma once
// A robot type bundles what the simulator needs to know about one kind of robot: its traits
// (robot_traits.hpp: size, whether it drives on the ground, what it can carry, its control
// period), its
// macro-actions (models/macro_action_kind.hpp, in index order), what it senses at a site, and a factory for the
// per-episode body (dynamics + low-level controller). Types are immutable once built from the
// scenario and shared by every episode (and thread); bodies are per simulator instance.
//
// New types register themselves in the RobotTypeRegistry (robot_registry.hpp) from their own
// source file in models/robots/; the engine and the simulator never name a concrete type.
// What it implements is defined in docs/sar-domain.md ("Robots and motion", "Observations": what
// each robot senses).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/continuous_system.hpp"
#include "engine/random_stream.hpp"
#include "models/macro_action_kind.hpp"
#include "models/motion/geometry.hpp"
#include "models/motion/orca.hpp"
#include "models/observation.hpp"
#include "models/robot_traits.hpp"

namespace models {

using motion::Rect;
using motion::Vec2;

// Ground truth of a site when a robot inside it senses it.
struct SiteCensus {
  int needing_help = 0;  // live victims at the site, not carried, not delivered
  int critical = 0;      // those of them with health below the critical level
};

// What a type factory may use besides its own parameters.
struct TypeBuildContext {
  Rect world;
  std::vector<Rect> walls;
  int site_count = 0;
};

struct Pose {
  Vec2 position = Vec2::Zero();
  double heading = 0.0;
};

// Inputs of a control tick, all taken from the state before the tick (synchronous update).
struct ControlInputs {
  double time = 0.0;
  double period = 0.0;                                 // until this robot's next control tick
  std::span<const motion::OrcaNeighbor> neighbors;     // ground types: the other ground robots
  std::span<const Rect> walls;                         // ground types: walls + world boundary slabs
};

// The per-episode physical robot: continuous state, held inputs, low-level controller.
class RobotBody {
 public:
  virtual ~RobotBody() = default;
  virtual const engine::ContinuousSystem& system() const = 0;
  // State vector, size system().dimension().
  std::vector<double>& state() { return x_; }
  const std::vector<double>& state() const { return x_; }

  // Back to `start` at rest, no goal, zero input.
  virtual void reset(const Pose& start) = 0;
  virtual Vec2 position(std::span<const double> x) const = 0;
  virtual double heading(std::span<const double> x) const = 0;
  // Planar velocity at state x under the held input.
  virtual Vec2 velocity(std::span<const double> x) const = 0;
  Vec2 position() const { return position(x_); }
  double heading() const { return heading(x_); }
  Vec2 velocity() const { return velocity(x_); }

  // Goals take effect at the next control tick: held inputs change only there.
  virtual void set_goal(const Vec2& goal) = 0;
  // No goal: from the next control tick, stay where it is as well as its dynamics allow
  // (a ground robot stops).
  virtual void clear_goal() = 0;
  // Computes the next input from `in` (old state) without applying it, then apply_control()
  // makes it the held input. `stream` is this robot's own motion stream.
  virtual void prepare_control(const ControlInputs& in, engine::RandomStream& stream) = 0;
  virtual void apply_control() = 0;
  // The held input, for traces and tests (e.g. a Dubins car: speed, turn rate).
  virtual std::span<const double> held_input() const = 0;

 protected:
  std::vector<double> x_;
};

class RobotType {
 public:
  virtual ~RobotType() = default;

  const std::string& name() const { return name_; }    // the scenario's name ("ugv")
  const std::string& model() const { return model_; }  // the registry entry that built it
  const RobotTraits& traits() const { return traits_; }
  std::span<const MacroAction> macro_actions() const { return macro_actions_; }
  int macro_action_count() const { return static_cast<int>(macro_actions_.size()); }
  // Its self states (how many victims it may carry, plus one; at least 2) and so the size of
  // its observation space in a world of `sites` sites (observation.hpp): 18 s^2 for a robot
  // that carries at most one, 9 (capacity + 1) s^2 above.
  int self_state_count() const { return models::self_state_count(traits_.carry_capacity); }
  int observation_count(int sites) const { return models::observation_count(sites, self_state_count()); }

  // Initiation sets as a function of the observation only, so that a learner can mask from
  // the observation alone. Default: each macro-action's own initiation test
  // (MacroActionKind::initiable); a type may narrow them.
  virtual void initiation_mask(const Observation& o, std::span<bool> mask) const;
  // The state reported for a site the robot is in. Default from traits().senses_health.
  virtual int sense(const SiteCensus& census) const;
  // Whether a robot of this type can travel from `from` to `to` (scenario validation).
  virtual bool reachable(const Vec2& from, const Vec2& to) const;
  virtual std::unique_ptr<RobotBody> make_body() const = 0;

 protected:
  RobotType(std::string name, std::string model, const RobotTraits& traits, std::vector<MacroAction> macro_actions);

 private:
  std::string name_, model_;
  RobotTraits traits_;
  std::vector<MacroAction> macro_actions_;
};

// The paper's macro-action sets (index order of the spec), from the registered built-in kinds
// (models/macro_action_kinds/): carriers {0 GoToMuster, 1 PickUp, 2.. GoToSite(1..s-1)}; others
// {0 GoToMuster, 1.. GoToSite(1..s-1)}. A type may append its own kinds.
std::vector<MacroAction> carrier_macro_actions(int site_count);
std::vector<MacroAction> observer_macro_actions(int site_count);

}  // namespace models
