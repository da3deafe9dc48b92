#pragma once
// The UGV's low-level controller, called at every control event: follow the planned path to
// the goal, derive a preferred velocity, make it collision-free with ORCA (neighbours and
// walls), escape deadlocks with a draw from the robot's own random stream, and track the
// result with Dubins-car controls.
//
// ORCA assumes holonomic agents and a Dubins car only approximates the velocity it is given, so
// a final safety check accepts the tracked arc only if, sampled over the period, the body keeps
// its distance from walls and from neighbours (predicted at constant velocity), and if at its
// end one of the car's two tightest turning circles is still clear of walls (driving round a
// clear circle is always possible, so a forward-only car never noses itself into a wall).
// Otherwise the same arc shortened, a stop, or a tight turn round the clearer circle is used.
//
// Deterministic given its inputs and the stream; the stream is drawn from only when an escape
// starts. Steady state allocates nothing (planning happens once per goal and on escapes).
// Known limit: four or more cars converging on one point can still jam nose to nose (a
// forward-only car cannot back out); 2-3 cars, and cars sent to region goals, resolve.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UGV motion).
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/random_stream.hpp"
#include "models/motion/dubins_car.hpp"
#include "models/motion/geometry.hpp"
#include "models/motion/orca.hpp"
#include "models/motion/path_planner.hpp"

namespace models::motion {

struct UgvNavigatorParams {
  DubinsLimits limits;
  OrcaParams orca;
  double radius = 0.3;
  double goal_tolerance = 0.05;
  // Extra radius given to ORCA so that the Dubins tracking error does not eat into the body.
  double orca_margin = 0.15;
  // Preferred speed ramps down linearly within this distance of the goal.
  double slow_down_distance = 0.6;
  // A path waypoint counts as passed within this distance (or when the next one is visible).
  double waypoint_tolerance = 0.25;
  // Deadlock: slower than max(stall_speed, stall_ratio * preferred speed) for stall_time
  // while farther than stall_distance from the goal (a Dubins car cannot back out of a jam,
  // so this must fire while there is still room to turn, not only at a standstill).
  // Escape: for escape_time the preferred velocity is rotated by a random angle, magnitude
  // uniform in [escape_min_angle, escape_max_angle], random side; tight turns are then tried
  // before stopping; the path is replanned afterwards.
  double stall_speed = 0.05;
  double stall_ratio = 0.25;
  double stall_time = 1.0;
  double stall_distance = 0.3;
  double escape_time = 1.0;
  double escape_min_angle = 0.6;
  double escape_max_angle = 1.5;
  // Final check of the commanded arc: the body must keep this much beyond touching walls and
  // neighbours (predicted at constant velocity), or at least not get closer; the same holds
  // for the wall clearance of the better of its two tightest turning circles.
  double safety_margin = 0.02;
};

enum class NavigatorStatus : std::uint8_t { idle, moving, arrived, unreachable };

class UgvNavigator {
 public:
  UgvNavigator(const UgvNavigatorParams& params, const PathPlanner* planner /* nullptr = open space */);

  // The path is planned lazily at the next control() call, from the position given there.
  void set_goal(const Vec2& goal);
  void clear_goal();
  bool has_goal() const { return has_goal_; }
  const Vec2& goal() const { return goal_; }
  bool at_goal(const Vec2& position) const;

  // Controls for the next control_period. `velocity` is the car's current planar velocity,
  // `neighbors` the other ground robots (any distance; far ones are ignored), `walls` what ORCA
  // avoids (typically the planner's walls plus boundary_walls(world)). `speed_factor` scales
  // the speed available this period (process noise), in (0, 1].
  DubinsControl control(const Vec2& position, double heading, const Vec2& velocity,
                        std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls, double control_period,
                        engine::RandomStream& stream, double speed_factor = 1.0);

  NavigatorStatus status() const { return status_; }
  const std::vector<Vec2>& path() const { return path_; }
  bool escaping() const { return escape_left_ > 0.0; }
  const Vec2& preferred_velocity() const { return preferred_; }  // of the last control() call
  const Vec2& orca_result() const { return orca_velocity_; }     // of the last control() call
  const UgvNavigatorParams& params() const { return params_; }

 private:
  // The unit heading vector, computed at most once per control() call.
  struct Forward {
    double heading;
    bool ready = false;
    Vec2 value = Vec2::Zero();
    const Vec2& get() {
      if (!ready) {
        value = Vec2(std::cos(heading), std::sin(heading));
        ready = true;
      }
      return value;
    }
  };
  Vec2 path_preferred_velocity(const Vec2& position, Forward& forward, double max_speed);
  DubinsControl make_safe(const Vec2& position, Forward& forward, const DubinsControl& control,
                          std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls,
                          double control_period, double max_speed);
  double arc_violation(const Vec2& position, const Vec2& forward, const DubinsControl& control,
                       std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls,
                       double control_period) const;
  double turning_circle_clearance(const Vec2& position, const Vec2& left, double side,
                                  std::span<const Rect> walls) const;
  double way_out_clearance(const Vec2& position, const Vec2& left, std::span<const Rect> walls) const;

  UgvNavigatorParams params_;
  const PathPlanner* planner_;
  bool has_goal_ = false;
  bool needs_plan_ = false;
  Vec2 goal_ = Vec2::Zero();
  std::vector<Vec2> path_;
  std::size_t waypoint_ = 0;
  NavigatorStatus status_ = NavigatorStatus::idle;
  double stall_elapsed_ = 0.0;
  double escape_left_ = 0.0;
  double escape_angle_ = 0.0;
  Vec2 preferred_ = Vec2::Zero();
  Vec2 orca_velocity_ = Vec2::Zero();
  OrcaWorkspace workspace_;
  PlanWorkspace plan_workspace_;
  std::vector<Vec2> planned_;                 // scratch for planning
  std::vector<Rect> near_walls_;              // scratch for make_safe
  std::vector<OrcaNeighbor> near_neighbors_;  // scratch for make_safe
};

}  // namespace models::motion
