#pragma once
// A SAR scenario: world, sites, walls, victims, robot types and robots, communication,
// observation noise, macro-action timeout, episode horizon and discount, and the simulator's
// numerical settings. Every number of the domain spec is a field of the scenario JSON
// (configs/scenarios/*.json); load_scenario() is the one place where that JSON is read and
// validated (robot types read their own parameter block through the same strict reader).
// A Scenario is immutable once loaded and may be shared by any number of episodes/threads.
// What it implements is defined in docs/sar-domain.md (every section; the fields:
// configs/scenarios/README.md).
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "models/robot_type.hpp"

namespace models {

// Limits that keep a scenario's size within what the machine can hold and run: world-grid
// cells (world.bounds / world.cell_size), walls (the path planner's visibility graph grows as
// the cube of the wall count) and primitive steps per episode (horizon / primitive_step).
inline constexpr double kMaxGridCells = 1e7;
inline constexpr std::size_t kMaxWalls = 200;
inline constexpr double kMaxEpisodeSteps = 1e7;

struct Site {
  std::string name;
  Rect rect;
  int capacity = 0;          // most victims it can hold (0 for the muster)
  std::vector<Vec2> cells;   // centres of the world-grid cells strictly inside it (victim spots)
};

struct VictimParams {
  int count = 6;
  double initial_health_min = 0.2;
  double initial_health_max = 1.0;
  double decay_rate = 0.01;       // health per second
  double critical_health = 0.3;   // "critical" below this
};

struct RobotSpec {
  int type = 0;  // index into Scenario::types
  Pose start;
};

// Ranges are per unordered pair of robot types ("between": [a, b], Chebyshev distance). A
// range is not required for every pair: a pair that is not listed never communicates. The
// loader warns (Scenario::warnings) for each listed-less pair of which the scenario has
// robots on both sides.
struct CommunicationParams {
  double period = 1.0;               // s between exchange attempts of a pair in range
  double success_probability = 0.95;
  int type_count = 0;
  std::vector<double> ranges;        // type_count^2, symmetric; < 0: the pair never communicates
  double range(int type_a, int type_b) const { return ranges[static_cast<std::size_t>(type_a * type_count + type_b)]; }
};

struct SimulationParams {
  double guard_spacing = 0.1;    // most distance a robot moves between two guard checks
  double time_tolerance = 1e-9;  // s, bisection tolerance of guard crossings
};

struct Scenario {
  std::string name;
  std::string source;  // file it was loaded from (or the name given to parse_scenario)
  Rect world;
  double cell_size = 1.0;
  std::vector<Site> sites;  // sites[0] is the muster
  std::vector<Rect> walls;  // block ground robots only
  VictimParams victims;
  std::vector<std::shared_ptr<const RobotType>> types;
  std::vector<RobotSpec> robots;
  CommunicationParams communication;
  double observation_noise = 0.0;  // probability that a reported state is replaced by a random one
  double macro_action_timeout = 60.0;
  double primitive_step = 1.0;     // s, one primitive action ("do nothing" when a PickUp finds no victim)
  double horizon = 120.0;
  double discount = 0.99;          // per second
  SimulationParams simulation;
  // What is allowed but probably not meant ("file: field: message"), e.g. a pair of robots
  // that can never communicate. load_scenario() prints each to stderr; parse_scenario() only
  // fills them.
  std::vector<std::string> warnings;

  int site_count() const { return static_cast<int>(sites.size()); }
  int robot_count() const { return static_cast<int>(robots.size()); }
  const RobotType& robot_type(int robot) const { return *types[static_cast<std::size_t>(robots[static_cast<std::size_t>(robot)].type)]; }
  // -1 when there is no type of that name.
  int type_index(const std::string& name) const;
};

// Loads and validates a scenario file; throws engine::InputError naming the file, the field
// and what was expected.
Scenario load_scenario(const std::string& path);
// Same from JSON text; `source` names it in error messages.
Scenario parse_scenario(const std::string& json_text, const std::string& source);

}  // namespace models
