#include "models/scenario.hpp"

#include <cmath>
#include <iostream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"
#include "models/robot_registry.hpp"

namespace models {

namespace {

using engine::format_number;
using engine::Interval;
using engine::JsonArray;
using engine::JsonObject;
using nlohmann::json;

Rect rect_of(const engine::Rect4& r) { return {r[0], r[1], r[2], r[3]}; }

bool interiors_overlap(const Rect& a, const Rect& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

bool inside(const Rect& outer, const Rect& inner) {
  return inner.x0 >= outer.x0 && inner.x1 <= outer.x1 && inner.y0 >= outer.y0 && inner.y1 <= outer.y1;
}

std::string rect_text(const Rect& r) {
  std::string s;
  s.append("[").append(format_number(r.x0)).append(", ").append(format_number(r.x1));
  s.append(", ").append(format_number(r.y0)).append(", ").append(format_number(r.y1)).append("]");
  return s;
}

// Centres of the world-grid cells strictly inside `site`. read_world bounds the grid to
// kMaxGridCells, so the counts fit an int and the loops end.
std::vector<Vec2> cell_centres(const Rect& world, double cell, const Rect& site) {
  std::vector<Vec2> out;
  const int nx = static_cast<int>(std::floor(world.width() / cell + 1e-9));
  const int ny = static_cast<int>(std::floor(world.height() / cell + 1e-9));
  const int i0 = std::max(0, static_cast<int>(std::floor((site.x0 - world.x0) / cell)) - 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((site.y0 - world.y0) / cell)) - 1);
  const int i1 = std::min(nx, static_cast<int>(std::ceil((site.x1 - world.x0) / cell)) + 1);
  const int j1 = std::min(ny, static_cast<int>(std::ceil((site.y1 - world.y0) / cell)) + 1);
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      const Vec2 c{world.x0 + (i + 0.5) * cell, world.y0 + (j + 0.5) * cell};
      if (site.contains_strictly(c)) out.push_back(c);
    }
  return out;
}

void read_world(const JsonObject& root, Scenario& s) {
  const JsonObject world = root.object("world");
  s.world = rect_of(world.rect("bounds"));
  s.cell_size = world.number("cell_size", Interval::positive(std::min(s.world.width(), s.world.height())));
  world.finish();
  const double cells = std::floor(s.world.width() / s.cell_size + 1e-9) * std::floor(s.world.height() / s.cell_size + 1e-9);
  if (!(cells <= kMaxGridCells))
    world.fail("cell_size", "expected a cell size giving at most " + format_number(kMaxGridCells) + " grid cells, got " +
                                format_number(cells) + " cells (about " + format_number(std::ceil(cells * 16 / 1e9)) +
                                " GB of cell centres) for the world " + rect_text(s.world));
}

void read_sites(const JsonObject& root, Scenario& s) {
  const JsonArray sites = root.array("sites", 2, 64);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const JsonObject o = sites.object(i);
    Site site;
    site.name = o.string("name");
    site.rect = rect_of(o.rect("rect"));
    site.capacity = static_cast<int>(o.integer("capacity", 0, 1000));
    o.finish();
    if (!inside(s.world, site.rect))
      o.fail("rect", "expected a rectangle inside the world " + rect_text(s.world) + ", got " + rect_text(site.rect));
    if (i == 0 && site.capacity != 0) o.fail("capacity", "expected 0 for site 0 (the muster, which holds no victims)");
    site.cells = cell_centres(s.world, s.cell_size, site.rect);
    if (i > 0 && static_cast<int>(site.cells.size()) < site.capacity)
      o.fail("capacity", "expected at most the " + std::to_string(site.cells.size()) +
                             " grid cells strictly inside the site, got " + std::to_string(site.capacity));
    for (std::size_t j = 0; j < s.sites.size(); ++j) {
      if (s.sites[j].name == site.name) o.fail("name", "expected a name not used by another site, got \"" + site.name + "\"");
      if (interiors_overlap(s.sites[j].rect, site.rect))
        o.fail("rect", "expected a rectangle not overlapping site " + std::to_string(j) + " (" + s.sites[j].name + ")");
    }
    s.sites.push_back(std::move(site));
  }
}

void read_walls(const JsonObject& root, Scenario& s) {
  const JsonArray walls = root.array("walls", 0, kMaxWalls);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const Rect w = rect_of(walls.rect(i));
    if (!inside(s.world, w)) walls.fail(i, "expected a wall inside the world " + rect_text(s.world) + ", got " + rect_text(w));
    for (std::size_t j = 0; j < s.sites.size(); ++j)
      if (interiors_overlap(w, s.sites[j].rect))
        walls.fail(i, "expected a wall not overlapping site " + std::to_string(j) + " (" + s.sites[j].name + "), got " +
                          rect_text(w));
    s.walls.push_back(w);
  }
}

void read_victims(const JsonObject& root, Scenario& s) {
  const JsonObject v = root.object("victims");
  int total_capacity = 0;
  for (const Site& site : s.sites) total_capacity += site.capacity;
  s.victims.count = static_cast<int>(v.integer("count", 0, 100000));
  if (s.victims.count > total_capacity)
    v.fail("count", "expected at most the total capacity of the sites (" + std::to_string(total_capacity) + "), got " +
                        std::to_string(s.victims.count));
  s.victims.initial_health_min = v.number("initial_health_min", Interval{0.0, 1.0, true, false});
  s.victims.initial_health_max = v.number("initial_health_max", Interval::closed(s.victims.initial_health_min, 1.0));
  s.victims.decay_rate = v.number("decay_rate", Interval::positive(1e6));
  s.victims.critical_health = v.number("critical_health", Interval::closed(0.0, 1.0));
  v.finish();
}

void read_robot_types(const JsonObject& root, Scenario& s) {
  const JsonObject types = root.object("robot_types");
  const std::vector<std::string> names = types.keys();
  if (names.empty()) types.fail_here("expected at least one robot type");
  TypeBuildContext context{s.world, s.walls, s.site_count()};
  for (const std::string& name : names) {
    const JsonObject params = types.object(name);
    const std::string model = params.string("model");
    const RobotTypeFactory factory = RobotTypeRegistry::instance().find(model);
    if (!factory) {
      std::string known;
      for (const std::string& m : RobotTypeRegistry::instance().models()) known += (known.empty() ? "" : ", ") + m;
      params.fail("model", "expected a registered robot model (" + known + "), got \"" + model + "\"");
    }
    s.types.push_back(factory(name, params, context));
  }
}

void read_robots(const JsonObject& root, Scenario& s) {
  const JsonArray robots = root.array("robots", 1, 1000);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const JsonObject o = robots.object(i);
    RobotSpec r;
    const std::string type = o.string("type");
    r.type = s.type_index(type);
    if (r.type < 0) o.fail("type", "expected the name of an entry of robot_types, got \"" + type + "\"");
    const auto start = o.point("start");
    r.start.position = {start[0], start[1]};
    r.start.heading = o.number("heading", Interval::closed(-2.0 * std::numbers::pi, 2.0 * std::numbers::pi));
    o.finish();
    const RobotTraits& t = s.types[static_cast<std::size_t>(r.type)]->traits();
    if (!s.world.contains(r.start.position)) o.fail("start", "expected a point inside the world " + rect_text(s.world));
    if (t.ground) {
      if (!s.world.inflated(-t.radius).contains(r.start.position))
        o.fail("start", "expected a point at least the robot radius from the world boundary");
      for (const Rect& w : s.walls)
        if (w.distance(r.start.position) < t.radius) o.fail("start", "expected a point at least the robot radius from every wall");
      for (std::size_t j = 0; j < s.robots.size(); ++j) {
        const RobotTraits& u = s.types[static_cast<std::size_t>(s.robots[j].type)]->traits();
        if (u.ground && (s.robots[j].start.position - r.start.position).norm() < t.radius + u.radius)
          o.fail("start", "expected a point not overlapping ground robot " + std::to_string(j));
      }
    }
    s.robots.push_back(r);
  }
}

void read_communication(const JsonObject& root, Scenario& s) {
  const JsonObject c = root.object("communication");
  s.communication.period = c.number("period", Interval::positive(1e6));
  s.communication.success_probability = c.number("success_probability", Interval::closed(0.0, 1.0));
  const std::string metric = c.string("distance");
  if (metric != "chebyshev") c.fail("distance", "expected \"chebyshev\" (the only distance implemented), got \"" + metric + "\"");
  const int n = static_cast<int>(s.types.size());
  s.communication.type_count = n;
  s.communication.ranges.assign(static_cast<std::size_t>(n * n), -1.0);
  const JsonArray ranges = c.array("ranges", 0, 10000);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const JsonObject r = ranges.object(i);
    const JsonArray between = r.array("between", 2, 2);
    const std::string a = between.string(0), b = between.string(1);
    const int ta = s.type_index(a), tb = s.type_index(b);
    if (ta < 0) between.fail(0, "expected a robot type name, got \"" + a + "\"");
    if (tb < 0) between.fail(1, "expected a robot type name, got \"" + b + "\"");
    const double range = r.number("range", Interval::non_negative(1e6));
    r.finish();
    double& slot = s.communication.ranges[static_cast<std::size_t>(ta * n + tb)];
    if (slot >= 0.0) r.fail("between", "expected a pair of types not listed before");
    slot = range;
    s.communication.ranges[static_cast<std::size_t>(tb * n + ta)] = range;
  }
  c.finish();
  // A pair of types without a range never communicates: allowed (a lone scout), but said.
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  for (const RobotSpec& r : s.robots) ++count[static_cast<std::size_t>(r.type)];
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const int na = count[static_cast<std::size_t>(a)], nb = count[static_cast<std::size_t>(b)];
      if (s.communication.range(a, b) >= 0.0 || na == 0 || nb == 0 || (a == b && na < 2)) continue;
      s.warnings.push_back(c.source().file + ": " + c.key_path("ranges") + ": no range for the pair of types (" +
                           s.types[static_cast<std::size_t>(a)]->name() + ", " +
                           s.types[static_cast<std::size_t>(b)]->name() + "), so their robots never communicate");
    }
}

void check_reachability(const Scenario& s, const JsonObject& root) {
  for (std::size_t r = 0; r < s.robots.size(); ++r) {
    const RobotType& type = *s.types[static_cast<std::size_t>(s.robots[r].type)];
    for (std::size_t i = 0; i < s.sites.size(); ++i)
      if (!type.reachable(s.robots[r].start.position, s.sites[i].rect.center()))
        root.fail("sites[" + std::to_string(i) + "]",
                  "expected a site reachable by every robot: the centre of site " + std::to_string(i) + " (" + s.sites[i].name +
                      ") cannot be reached by robot " + std::to_string(r) + " (type " + type.name() +
                      ") from its start around the walls");
  }
}

}  // namespace

int Scenario::type_index(const std::string& type_name) const {
  for (std::size_t i = 0; i < types.size(); ++i)
    if (types[i]->name() == type_name) return static_cast<int>(i);
  return -1;
}

Scenario parse_scenario(const std::string& json_text, const std::string& source) {
  const engine::JsonSource file{source};
  const json doc = engine::parse_json_text(json_text, source);
  const JsonObject root(doc, file);
  Scenario s;
  s.source = source;
  s.name = root.string("name");
  root.string("description");
  read_world(root, s);
  read_sites(root, s);
  read_walls(root, s);
  read_victims(root, s);
  read_robot_types(root, s);
  read_robots(root, s);
  read_communication(root, s);
  {
    const JsonObject o = root.object("observation");
    s.observation_noise = o.number("noise", Interval::closed(0.0, 1.0));
    o.finish();
  }
  {
    const JsonObject m = root.object("macro_actions");
    s.macro_action_timeout = m.number("timeout", Interval::positive(1e9));
    s.primitive_step = m.number("primitive_step", Interval::positive(1e6));
    m.finish();
  }
  {
    const JsonObject e = root.object("episode");
    s.horizon = e.number("horizon", Interval::positive(1e9));
    s.discount = e.number("discount", Interval{0.0, 1.0, true, false});
    e.finish();
  }
  {
    const double steps = s.horizon / s.primitive_step;
    if (!(steps <= kMaxEpisodeSteps))
      root.fail("macro_actions.primitive_step",
                "expected a step giving at most " + format_number(kMaxEpisodeSteps) + " primitive steps per episode, got " +
                    format_number(steps) + " (episode.horizon " + format_number(s.horizon) + " / primitive_step " +
                    format_number(s.primitive_step) + "): one episode would take hours");
  }
  {
    const JsonObject m = root.object("simulation");
    s.simulation.guard_spacing = m.number("guard_spacing", Interval::positive(1e3));
    s.simulation.time_tolerance = m.number("time_tolerance", Interval{1e-15, 1e-3, false, false});
    m.finish();
  }
  root.finish();
  check_reachability(s, root);
  return s;
}

Scenario load_scenario(const std::string& path) {
  Scenario s = parse_scenario(engine::read_text_file(path), path);
  for (const std::string& w : s.warnings) std::cerr << "warning: " << w << "\n";
  return s;
}

}  // namespace models
