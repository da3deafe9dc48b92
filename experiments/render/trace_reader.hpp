#pragma once
// Reading a SAR episode trace (models/trace_format.md, `macdec-sar-trace` version 1) into a
// small typed struct, validated in one place: every error names the trace and the field
// ("steps[3].robots[1].x: expected a number"). Plus the state of the episode at any time T
// (frame_at), which both the SVG picture and the tests use.
//
// Time between control steps: discrete state (victim status, who carries what, running
// macro-action) is that of the last recorded step at or before T; robot poses are linearly
// interpolated between that step and the next one (heading along the shorter arc); health is
// exact at T (initial_health - decay_rate * T, 1 once delivered, 0 once dead or past its
// death time).
// What it implements is defined in models/trace_format.md and docs/sar-domain.md ("World and
// victims").
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "models/victim_status.hpp"

namespace experiments::render {

struct Box {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

struct SiteInfo {
  std::string name;
  Box rect;
  int capacity = 0;
  bool muster = false;
};

struct RobotTypeInfo {
  std::string name, model;
  double radius = 0.3;
  bool ground = true;
  int carry_capacity = 0;
  double control_period = 0.1;
  std::vector<std::string> macro_actions;
};

struct RobotInfo {
  std::string type;
  int type_index = 0;  // into Trace::robot_types
  double radius = 0.3;
  bool ground = true;
  double x = 0, y = 0, heading = 0;  // start pose
};

struct VictimInfo {
  int site = 0;
  double x = 0, y = 0;
  double initial_health = 1, decay_rate = 0.01, death_time = 100;
};

// The models' states and names (models/victim_status.hpp), the ones the simulator writes.
using models::VictimStatus;
using models::victim_status_name;

struct RobotState {
  double x = 0, y = 0, heading = 0;
  int carrying = -1;      // victim index or -1: the first it carries
  std::vector<int> carried;  // every victim it carries (the trace's list for a type carrying several)
  bool carries(int v) const { return std::find(carried.begin(), carried.end(), v) != carried.end(); }
  int macro_action = -1;  // index into its type's macro_actions, -1 before the first decision
};

struct Step {
  double t = 0;
  std::vector<RobotState> robots;
  std::vector<VictimStatus> victims;
  std::vector<double> health;
};

struct EventInfo {
  double t = 0;
  std::string kind;
  int robot = -1, victim = -1;
};

struct SummaryInfo {
  int saved = 0, lost = 0, alive = 0;
  double discounted_return = 0, length = 0;
};

struct Trace {
  std::string source;  // where it was read from (for messages)
  std::string scenario_name, scenario_source;
  std::uint64_t seed = 0, episode = 0;
  double discount = 0.99, horizon = 0;
  Box world;
  double cell_size = 1;
  std::vector<SiteInfo> sites;  // sites[0] is the muster
  std::vector<Box> walls;
  std::vector<RobotTypeInfo> robot_types;
  std::vector<RobotInfo> robots;
  std::vector<VictimInfo> victims;
  std::vector<Step> steps;  // non-empty, t non-decreasing
  std::vector<EventInfo> events;
  SummaryInfo summary;
  // The critical level is not in the trace: a top-level `critical_health` if present, else
  // inferred from the first `critical` event after t = 0, else kDefaultCriticalHealth.
  double critical_health = 0.3;
  nlohmann::json document;  // the trace as read (embedded by the HTML replay)

  double end_time() const;  // max(last step, summary.length)
};

inline constexpr double kDefaultCriticalHealth = 0.3;
// Health at or above this is "high" (green); between critical and this "medium" (yellow).
inline constexpr double kHighHealth = 0.6;

// Throws engine::InputError naming `source` and the field; unknown keys are refused.
Trace parse_trace(const nlohmann::json& document, const std::string& source);
// Missing file, unreadable file, JSON syntax error or a malformed trace: engine::InputError.
Trace read_trace_file(const std::string& path);

enum class HealthClass { high, medium, critical, deceased, delivered };
const char* health_class_name(HealthClass c);
HealthClass health_class(double health, double critical_health);

struct VictimFrame {
  VictimStatus status = VictimStatus::waiting;  // of the step, or dead once past death_time
  double health = 0;
  HealthClass health_class = HealthClass::high;
  double x = 0, y = 0;  // where to draw it (carrier, site, muster slot)
  int carrier = -1;
};

struct Frame {
  double t = 0;
  std::size_t step = 0;  // last step at or before t (the first one if t is before it)
  std::vector<RobotState> robots;
  std::vector<VictimFrame> victims;
};

// T must be in [0, trace.end_time()] (std::invalid_argument otherwise).
Frame frame_at(const Trace& trace, double t);

}  // namespace experiments::render
