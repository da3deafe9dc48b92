#include "experiments/render/trace_reader.hpp"

#include "engine/json_input.hpp"

#include "models/event_record.hpp"
#include "models/motion/geometry.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

namespace experiments::render {

using json = nlohmann::json;

namespace {

using engine::JsonArray;
using engine::JsonObject;

constexpr double kMaxDouble = std::numeric_limits<double>::max();

// [x0, x1, y0, y1] with x0 <= x1 and y0 <= y1.
Box box_of(const engine::Rect4& r) { return {r[0], r[1], r[2], r[3]}; }

// One of the names the simulator writes (models::kVictimStatusNames).
VictimStatus parse_status(const JsonArray& a, std::size_t i) {
  constexpr auto& names = models::kVictimStatusNames;
  static_assert(names.size() == 4, "list every state below");
  return *models::parse_victim_status(a.choice(i, {names[0], names[1], names[2], names[3]}));
}

}  // namespace

const char* health_class_name(HealthClass c) {
  switch (c) {
    case HealthClass::high: return "high";
    case HealthClass::medium: return "medium";
    case HealthClass::critical: return "critical";
    case HealthClass::deceased: return "deceased";
    case HealthClass::delivered: return "delivered";
  }
  return "?";
}

HealthClass health_class(double health, double critical_health) {
  if (health <= 0) return HealthClass::deceased;
  if (health < critical_health) return HealthClass::critical;
  if (health < kHighHealth) return HealthClass::medium;
  return HealthClass::high;
}

double Trace::end_time() const { return std::max(steps.back().t, summary.length); }

namespace {

// parse_trace's passes, one per top-level section. Their order is fixed: later ones use
// earlier results, and it decides which error is reported first.

void read_header(const JsonObject& root, Trace& tr) {
  root.choice("format", {"macdec-sar-trace"});
  root.integer("version", 1, 1);
  const JsonObject scenario = root.object("scenario");
  scenario.only({"name", "source"});
  tr.scenario_name = scenario.string("name");
  tr.scenario_source = scenario.string("source");
  tr.seed = root.unsigned_integer("seed");
  tr.episode = root.unsigned_integer("episode");
  tr.discount = root.number("discount", 0, 1);
  tr.horizon = root.number("horizon", 0, 1e9);
  const JsonObject world = root.object("world");
  world.only({"bounds", "cell_size"});
  tr.world = box_of(world.rect("bounds"));
  tr.cell_size = world.number("cell_size", 1e-9, 1e9);
}

void read_sites(const JsonObject& root, Trace& tr) {
  const JsonArray sites = root.array("sites", 1);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const JsonObject s = sites.object(i);
    s.only({"index", "name", "rect", "capacity", "muster"});
    SiteInfo info;
    s.integer("index", static_cast<std::int64_t>(i), static_cast<std::int64_t>(i));
    info.name = s.string("name");
    info.rect = box_of(s.rect("rect", false));
    info.capacity = static_cast<int>(s.integer("capacity", 0, 1 << 20));
    info.muster = s.boolean("muster");
    if (info.muster != (i == 0)) s.fail("muster", i == 0 ? "expected true: site 0 is the muster" : "expected false: only site 0 is the muster");
    tr.sites.push_back(std::move(info));
  }
  const JsonArray walls = root.array("walls");
  for (std::size_t i = 0; i < walls.size(); ++i) tr.walls.push_back(box_of(walls.rect(i, false)));
}

void read_robot_types(const JsonObject& root, Trace& tr) {
  const JsonArray types = root.array("robot_types", 1);
  for (std::size_t i = 0; i < types.size(); ++i) {
    const JsonObject t = types.object(i);
    t.only({"name", "model", "radius", "ground", "carry_capacity", "control_period", "macro_actions"});
    RobotTypeInfo info;
    info.name = t.string("name");
    info.model = t.string("model");
    info.radius = t.number("radius", 0, 1e6);
    info.ground = t.boolean("ground");
    info.carry_capacity = static_cast<int>(t.integer("carry_capacity", 0, 1 << 20));
    info.control_period = t.number("control_period", 0, 1e6);
    const JsonArray mas = t.array("macro_actions");
    for (std::size_t k = 0; k < mas.size(); ++k) info.macro_actions.push_back(mas.string(k));
    tr.robot_types.push_back(std::move(info));
  }
}

// Needs tr.robot_types.
void read_robots(const JsonObject& root, Trace& tr) {
  const JsonArray robots = root.array("robots", 1);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const JsonObject r = robots.object(i);
    r.only({"index", "type", "radius", "ground", "start"});
    RobotInfo info;
    r.integer("index", static_cast<std::int64_t>(i), static_cast<std::int64_t>(i));
    info.type = r.string("type");
    const auto it = std::find_if(tr.robot_types.begin(), tr.robot_types.end(),
                                 [&](const RobotTypeInfo& t) { return t.name == info.type; });
    if (it == tr.robot_types.end()) r.fail("type", "expected the name of a robot type, got \"" + info.type + "\"");
    info.type_index = static_cast<int>(it - tr.robot_types.begin());
    info.radius = r.number("radius", 0, 1e6);
    info.ground = r.boolean("ground");
    const JsonArray start = r.array("start", 3, 3);
    info.x = start.number(0);
    info.y = start.number(1);
    info.heading = start.number(2);
    tr.robots.push_back(std::move(info));
  }
}

// Needs tr.sites.
void read_victims(const JsonObject& root, Trace& tr) {
  const JsonArray victims = root.array("victims");
  const auto site_max = static_cast<std::int64_t>(tr.sites.size()) - 1;
  for (std::size_t i = 0; i < victims.size(); ++i) {
    const JsonObject v = victims.object(i);
    v.only({"index", "site", "position", "initial_health", "decay_rate", "death_time"});
    VictimInfo info;
    v.integer("index", static_cast<std::int64_t>(i), static_cast<std::int64_t>(i));
    info.site = static_cast<int>(v.integer("site", 0, site_max));
    const JsonArray pos = v.array("position", 2, 2);
    info.x = pos.number(0);
    info.y = pos.number(1);
    info.initial_health = v.number("initial_health", 0, 1e6);
    info.decay_rate = v.number("decay_rate", 0, 1e6);
    info.death_time = v.number("death_time", 0, kMaxDouble);
    tr.victims.push_back(info);
  }
}

// Needs tr.robots, tr.robot_types and tr.victims.
void read_steps(const JsonObject& root, Trace& tr) {
  const std::size_t n_robots = tr.robots.size(), n_victims = tr.victims.size();
  const JsonArray steps = root.array("steps", 1);
  tr.steps.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const JsonObject s = steps.object(i);
    s.only({"t", "robots", "victims", "health"});
    Step step;
    step.t = s.number("t", 0, kMaxDouble);
    if (i > 0 && step.t < tr.steps.back().t)
      s.fail("t", "expected a time not before the previous step's, got " + engine::format_number(step.t));
    const JsonArray rs = s.array("robots", n_robots, n_robots);
    for (std::size_t r = 0; r < n_robots; ++r) {
      const JsonObject f = rs.object(r);
      f.only({"x", "y", "heading", "carrying", "macro_action"});
      RobotState st;
      st.x = f.number("x");
      st.y = f.number("y");
      st.heading = f.number("heading");
      const auto last_victim = static_cast<std::int64_t>(n_victims) - 1;
      if (f.value("carrying").is_array()) {  // a type that carries several: every one
        const engine::JsonArray list = f.array("carrying", 0, n_victims);
        for (std::size_t k = 0; k < list.size(); ++k) {
          const int v = static_cast<int>(list.integer(k, 0, last_victim));
          if (st.carries(v)) list.fail(k, "expected a victim not listed twice, got " + std::to_string(v));
          st.carried.push_back(v);
        }
        st.carrying = st.carried.empty() ? -1 : st.carried.front();
      } else {
        st.carrying = static_cast<int>(f.integer("carrying", -1, last_victim));
        if (st.carrying >= 0) st.carried.push_back(st.carrying);
      }
      const auto n_ma = static_cast<std::int64_t>(tr.robot_types[static_cast<std::size_t>(tr.robots[r].type_index)].macro_actions.size());
      st.macro_action = static_cast<int>(f.integer("macro_action", -1, n_ma - 1));
      step.robots.push_back(st);
    }
    const JsonArray vs = s.array("victims", n_victims, n_victims);
    const JsonArray hs = s.array("health", n_victims, n_victims);
    for (std::size_t v = 0; v < n_victims; ++v) {
      step.victims.push_back(parse_status(vs, v));
      step.health.push_back(hs.number(v, engine::Interval::closed(0, 1e6)));
    }
    tr.steps.push_back(std::move(step));
  }
}

// Needs tr.robots and tr.victims.
void read_events(const JsonObject& root, Trace& tr) {
  const std::size_t n_robots = tr.robots.size(), n_victims = tr.victims.size();
  const JsonArray events = root.array("events");
  for (std::size_t i = 0; i < events.size(); ++i) {
    const JsonObject e = events.object(i);
    e.only({"t", "kind", "robot", "victim", "site", "macro_action", "macro_action_name", "observation",
            "observation_vector", "probability", "reason", "reward", "other_robot", "success"});
    EventInfo info;
    info.t = e.number("t", 0, kMaxDouble);
    info.kind = e.string("kind");
    if (e.has("robot")) info.robot = static_cast<int>(e.integer("robot", 0, static_cast<std::int64_t>(n_robots) - 1));
    if (e.has("victim")) info.victim = static_cast<int>(e.integer("victim", 0, static_cast<std::int64_t>(n_victims) - 1));
    tr.events.push_back(std::move(info));
  }
}

void read_summary(const JsonObject& root, Trace& tr) {
  const JsonObject summary = root.object("summary");
  summary.only({"saved", "lost", "alive", "discounted_return", "undiscounted_return", "length", "decisions",
                "communication_attempts", "communication_successes"});
  tr.summary.saved = static_cast<int>(summary.integer("saved", 0, 1 << 30));
  tr.summary.lost = static_cast<int>(summary.integer("lost", 0, 1 << 30));
  tr.summary.alive = static_cast<int>(summary.integer("alive", 0, 1 << 30));
  tr.summary.discounted_return = summary.number("discounted_return");
  tr.summary.length = summary.number("length", 0, kMaxDouble);
}

// Needs tr.events and tr.victims: without the field, inferred from the first "critical" event.
void read_critical_health(const JsonObject& root, Trace& tr) {
  tr.critical_health = kDefaultCriticalHealth;
  if (root.has("critical_health")) {
    tr.critical_health = root.number("critical_health", 0, 1e6);
  } else {
    for (const EventInfo& e : tr.events) {
      if (e.kind != models::event_kind_name(models::EventKind::critical) || e.victim < 0 || e.t <= 0) continue;
      const VictimInfo& v = tr.victims[static_cast<std::size_t>(e.victim)];
      tr.critical_health = v.initial_health - v.decay_rate * e.t;
      break;
    }
  }
}

}  // namespace

Trace parse_trace(const json& document, const std::string& source) {
  Trace tr;
  tr.source = source;
  const engine::JsonSource file{source};
  const JsonObject root(document, file);
  root.only({"format", "version", "scenario", "seed", "episode", "discount", "horizon", "world", "sites", "walls",
             "robot_types", "robots", "victims", "steps", "events", "summary", "critical_health"});
  read_header(root, tr);
  read_sites(root, tr);
  read_robot_types(root, tr);
  read_robots(root, tr);
  read_victims(root, tr);
  read_steps(root, tr);
  read_events(root, tr);
  read_summary(root, tr);
  read_critical_health(root, tr);
  tr.document = document;
  return tr;
}

Trace read_trace_file(const std::string& path) { return parse_trace(engine::read_json_file(path), path); }

Frame frame_at(const Trace& tr, double t) {
  const double end = tr.end_time();
  if (!(t >= 0 && t <= end)) {
    std::ostringstream s;
    s << "time " << t << " is outside the episode [0, " << end << "]";
    throw std::invalid_argument(s.str());
  }
  Frame f;
  f.t = t;
  // Last step at or before t.
  const auto it = std::upper_bound(tr.steps.begin(), tr.steps.end(), t, [](double x, const Step& s) { return x < s.t; });
  f.step = it == tr.steps.begin() ? 0 : static_cast<std::size_t>(it - tr.steps.begin()) - 1;
  const Step& a = tr.steps[f.step];
  const Step* b = f.step + 1 < tr.steps.size() ? &tr.steps[f.step + 1] : nullptr;
  const double alpha = b && b->t > a.t ? std::clamp((t - a.t) / (b->t - a.t), 0.0, 1.0) : 0.0;
  f.robots = a.robots;
  if (b && alpha > 0) {
    for (std::size_t r = 0; r < f.robots.size(); ++r) {
      const RobotState& p = a.robots[r];
      const RobotState& q = b->robots[r];
      f.robots[r].x = p.x + alpha * (q.x - p.x);
      f.robots[r].y = p.y + alpha * (q.y - p.y);
      f.robots[r].heading = models::motion::wrap_angle(p.heading + alpha * models::motion::wrap_angle(q.heading - p.heading));
    }
  }

  const Box& muster = tr.sites.front().rect;
  const double slot = 0.5;
  const int cols = std::max(1, static_cast<int>((muster.x1 - muster.x0 - 0.1) / slot));
  for (std::size_t v = 0; v < tr.victims.size(); ++v) {
    const VictimInfo& info = tr.victims[v];
    VictimFrame vf;
    vf.status = a.victims[v];
    vf.x = info.x;
    vf.y = info.y;
    if (vf.status == VictimStatus::delivered) {
      vf.health = 1;
      vf.health_class = HealthClass::delivered;
      const int k = static_cast<int>(v);
      vf.x = muster.x0 + slot * (0.5 + k % cols) + 0.05;
      vf.y = muster.y0 + slot * (0.5 + k / cols);
    } else {
      vf.health = vf.status == VictimStatus::dead ? 0.0 : std::max(0.0, info.initial_health - info.decay_rate * t);
      if (t >= info.death_time) vf.health = 0;
      if (vf.health <= 0) vf.status = VictimStatus::dead;
      vf.health_class = health_class(vf.health, tr.critical_health);
      // Carried now: with its carrier; otherwise where it was last carried, if ever.
      bool placed = false;
      for (std::size_t r = 0; r < a.robots.size() && !placed; ++r) {
        const std::vector<int>& load = a.robots[r].carried;
        const auto k = std::find(load.begin(), load.end(), static_cast<int>(v)) - load.begin();
        if (k == static_cast<std::ptrdiff_t>(load.size())) continue;
        vf.carrier = static_cast<int>(r);
        // Side by side across the robot when it carries several (0.3 m apart).
        const double offset = 0.3 * (static_cast<double>(k) - 0.5 * static_cast<double>(load.size() - 1));
        vf.x = f.robots[r].x + offset;
        vf.y = f.robots[r].y;
        placed = true;
      }
      for (std::size_t s = f.step + 1; s-- > 0 && !placed;) {
        for (const RobotState& rs : tr.steps[s].robots) {
          if (!rs.carries(static_cast<int>(v))) continue;
          vf.x = rs.x;
          vf.y = rs.y;
          placed = true;
          break;
        }
      }
    }
    f.victims.push_back(vf);
  }
  return f;
}

}  // namespace experiments::render
