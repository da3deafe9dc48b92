#include "models/trace.hpp"

#include "engine/io/atomic_file.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "models/motion/geometry.hpp"

namespace models {

using json = nlohmann::json;

namespace {

json rect_json(const Rect& r) { return json::array({r.x0, r.x1, r.y0, r.y1}); }

}  // namespace

void TraceRecorder::begin(const Scenario& s, std::uint64_t seed, std::uint64_t episode,
                          std::span<const Victim> victims) {
  scenario_ = &s;
  doc_ = json::object();
  doc_["format"] = "macdec-sar-trace";
  doc_["version"] = 1;
  doc_["scenario"] = {{"name", s.name}, {"source", s.source}};
  doc_["seed"] = seed;
  doc_["episode"] = episode;
  doc_["discount"] = s.discount;
  doc_["horizon"] = s.horizon;
  doc_["world"] = {{"bounds", rect_json(s.world)}, {"cell_size", s.cell_size}};
  json sites = json::array();
  for (std::size_t i = 0; i < s.sites.size(); ++i)
    sites.push_back({{"index", i},
                     {"name", s.sites[i].name},
                     {"rect", rect_json(s.sites[i].rect)},
                     {"capacity", s.sites[i].capacity},
                     {"muster", i == 0}});
  doc_["sites"] = std::move(sites);
  json walls = json::array();
  for (const Rect& w : s.walls) walls.push_back(rect_json(w));
  doc_["walls"] = std::move(walls);
  json types = json::array();
  for (const auto& t : s.types) {
    json mas = json::array();
    for (const MacroAction& m : t->macro_actions()) mas.push_back(macro_action_name(m));
    types.push_back({{"name", t->name()},
                     {"model", t->model()},
                     {"radius", t->traits().radius},
                     {"ground", t->traits().ground},
                     {"carry_capacity", t->traits().carry_capacity},
                     {"control_period", t->traits().control_period},
                     {"macro_actions", std::move(mas)}});
  }
  doc_["robot_types"] = std::move(types);
  json robots = json::array();
  for (std::size_t r = 0; r < s.robots.size(); ++r) {
    const RobotType& t = s.robot_type(static_cast<int>(r));
    const Pose& p = s.robots[r].start;
    robots.push_back({{"index", r},
                      {"type", t.name()},
                      {"radius", t.traits().radius},
                      {"ground", t.traits().ground},
                      {"start", json::array({p.position.x(), p.position.y(), p.heading})}});
  }
  doc_["robots"] = std::move(robots);
  json vs = json::array();
  for (std::size_t v = 0; v < victims.size(); ++v)
    vs.push_back({{"index", v},
                  {"site", victims[v].site},
                  {"position", json::array({victims[v].position.x(), victims[v].position.y()})},
                  {"initial_health", victims[v].initial_health},
                  {"decay_rate", victims[v].decay_rate},
                  {"death_time", victims[v].death_time()}});
  doc_["victims"] = std::move(vs);
  doc_["steps"] = json::array();
  doc_["events"] = json::array();
}

void TraceRecorder::step(double time, bool control_tick, std::span<const RobotSnapshot> robots,
                         std::span<const Victim> victims) {
  if (!control_tick) return;
  json rs = json::array();
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotSnapshot& r = robots[i];
    // A robot that may carry several: every victim it carries; else the one or -1 (as ever).
    json carrying = r.carrying;
    if (scenario_->robot_type(static_cast<int>(i)).traits().carry_capacity > 1)
      carrying = json(std::vector<int>(r.carried.begin(), r.carried.end()));
    rs.push_back({{"x", r.pose.position.x()},
                  {"y", r.pose.position.y()},
                  {"heading", motion::wrap_angle(r.pose.heading)},
                  {"carrying", std::move(carrying)},
                  {"macro_action", r.macro_action}});
  }
  json status = json::array(), health = json::array();
  for (const Victim& v : victims) {
    status.push_back(victim_status_name(v.status));
    health.push_back(v.health(time));
  }
  doc_["steps"].push_back({{"t", time}, {"robots", std::move(rs)}, {"victims", std::move(status)},
                           {"health", std::move(health)}});
}

void TraceRecorder::event(const EventRecord& e) {
  json j = {{"t", e.time}, {"kind", event_kind_name(e.kind)}};
  if (e.robot >= 0) j["robot"] = e.robot;
  switch (e.kind) {
    case EventKind::decision: {
      const RobotType& t = scenario_->robot_type(e.robot);
      const Observation o = decode_observation(e.observation, scenario_->site_count(), t.self_state_count());
      j["macro_action"] = e.macro_action;
      j["macro_action_name"] = macro_action_name(t.macro_actions()[static_cast<std::size_t>(e.macro_action)]);
      j["observation"] = e.observation;
      j["observation_vector"] = json::array(
          {o.self_state, o.location, o.location_state, o.second_location, o.second_location_state});
      j["probability"] = e.probability;
      break;
    }
    case EventKind::macro_action_end: {
      const RobotType& t = scenario_->robot_type(e.robot);
      j["macro_action"] = e.macro_action;
      if (e.macro_action >= 0)
        j["macro_action_name"] = macro_action_name(t.macro_actions()[static_cast<std::size_t>(e.macro_action)]);
      j["reason"] = end_reason_name(static_cast<EndReason>(e.reason));
      break;
    }
    case EventKind::site_entry:
    case EventKind::dropoff_start: j["site"] = e.site; break;
    case EventKind::pickup_start:
    case EventKind::pickup:
    case EventKind::critical: j["victim"] = e.victim; break;
    case EventKind::delivery:
    case EventKind::death:
      j["victim"] = e.victim;
      j["reward"] = e.value;
      break;
    case EventKind::communication:
      j["other_robot"] = e.other_robot;
      j["success"] = e.reason == 1;
      break;
    case EventKind::episode_end: j["reason"] = e.reason == 1 ? "horizon" : "no_victim_left"; break;
  }
  doc_["events"].push_back(std::move(j));
}

void TraceRecorder::end(const EpisodeSummary& s) {
  doc_["summary"] = {{"saved", s.saved},
                     {"lost", s.lost},
                     {"alive", s.alive},
                     {"discounted_return", s.discounted_return},
                     {"undiscounted_return", s.undiscounted_return},
                     {"length", s.length},
                     {"decisions", s.decisions},
                     {"communication_attempts", s.communication_attempts},
                     {"communication_successes", s.communication_successes}};
}

std::string TraceRecorder::text() const { return doc_.dump(1); }

void TraceRecorder::write(const std::string& path) const {
  // Atomically, and never over something that is not a regular file (engine/io/output_path.hpp).
  engine::write_file_atomically(path, text() + "\n");
}

}  // namespace models
