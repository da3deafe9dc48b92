#include "experiments/render/svg_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace experiments::render {

namespace {

constexpr const char* kFont = "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"";
constexpr const char* kUgvFill = "#3b6fb6";
constexpr const char* kUgvStroke = "#15325e";
constexpr const char* kUavFill = "#8e44ad";
constexpr const char* kUavStroke = "#4a1d5e";
constexpr const char* kSiteFill = "#fbe3c4";
constexpr const char* kSiteStroke = "#c07a2c";
constexpr const char* kMusterFill = "#cfe8fb";
constexpr const char* kMusterStroke = "#1f5fbf";
constexpr const char* kWallFill = "#555555";
constexpr const char* kDeliveredRing = "#1f5fbf";

// Concatenation through a stream (GCC 12 warns falsely on "literal" + std::string chains).
template <class... A>
std::string cat(const A&... a) {
  std::ostringstream o;
  (o << ... << a);
  return o.str();
}

// Compact number: at most 2 decimals, no trailing zeros.
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string fixed(double x, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

void rect(std::ostringstream& o, const SvgLayout& L, const Box& b, const char* fill, const char* stroke,
          double stroke_width, const std::string& extra = "") {
  o << "<rect x=\"" << num(L.x(b.x0)) << "\" y=\"" << num(L.y(b.y1)) << "\" width=\"" << num((b.x1 - b.x0) * L.scale)
    << "\" height=\"" << num((b.y1 - b.y0) * L.scale) << "\" fill=\"" << fill << "\" stroke=\"" << stroke
    << "\" stroke-width=\"" << num(stroke_width) << "\"" << extra << "/>\n";
}

void text(std::ostringstream& o, double x, double y, double size, const std::string& s,
          const std::string& extra = "") {
  o << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << num(size) << "\" " << kFont << extra
    << ">" << xml_escape(s) << "</text>\n";
}

// The shapes of a ground robot (an arrow pointing along +x) and an aerial one (a quadrotor),
// centred at the origin with radius r pixels, in SVG coordinates, in the colours of its type.
void ugv_shape(std::ostringstream& o, double r, const RobotStyle& c) {
  o << "<polygon points=\"" << num(-r) << "," << num(-0.8 * r) << " " << num(0.55 * r) << "," << num(-0.8 * r) << " "
    << num(1.45 * r) << ",0 " << num(0.55 * r) << "," << num(0.8 * r) << " " << num(-r) << "," << num(0.8 * r)
    << "\" fill=\"" << c.fill << "\" stroke=\"" << c.stroke << "\" stroke-width=\"1.5\" stroke-linejoin=\"round\"/>\n";
}

void uav_shape(std::ostringstream& o, double r, const RobotStyle& c) {
  const double a = 0.75 * r, rotor = 0.45 * r;
  o << "<g fill=\"" << c.fill << "\" fill-opacity=\"0.35\" stroke=\"" << c.stroke << "\" stroke-width=\"1.2\">\n";
  for (const double dx : {-a, a})
    for (const double dy : {-a, a})
      o << "<line x1=\"0\" y1=\"0\" x2=\"" << num(dx) << "\" y2=\"" << num(dy) << "\"/><circle cx=\"" << num(dx)
        << "\" cy=\"" << num(dy) << "\" r=\"" << num(rotor) << "\"/>\n";
  o << "</g>\n<circle cx=\"0\" cy=\"0\" r=\"" << num(0.38 * r) << "\" fill=\"" << c.fill << "\" stroke=\"" << c.stroke
    << "\" stroke-width=\"1.2\"/>\n<line x1=\"0\" y1=\"0\" x2=\"" << num(1.5 * r)
    << "\" y2=\"0\" stroke=\"" << c.stroke << "\" stroke-width=\"2\" stroke-linecap=\"round\"/>\n";
}

void robot_shape(std::ostringstream& o, bool ground, double r, const RobotStyle& c) {
  if (ground)
    ugv_shape(o, r, c);
  else
    uav_shape(o, r, c);
}

// The legend's entry of a robot type: "name (ground, arrow = heading, carries 2)".
std::string type_label(const RobotTypeInfo& t) {
  std::string s = t.name + " (" + (t.ground ? "ground, arrow = heading" : "aerial, quadrotor");
  if (t.carry_capacity > 0) s += ", carries " + std::to_string(t.carry_capacity);
  return s + ")";
}

// The legend's robot types, wrapped into rows that fit `width` pixels: the x of each entry
// (from the row start) and its row.
struct LegendSlot {
  double x = 0;
  int row = 0;
};
std::vector<LegendSlot> type_slots(const Trace& tr, double width) {
  std::vector<LegendSlot> out;
  double x = 0;
  int row = 0;
  for (const RobotTypeInfo& t : tr.robot_types) {
    const double w = 40 + 7.0 * static_cast<double>(type_label(t).size());
    if (x > 0 && x + w > width) {
      x = 0;
      ++row;
    }
    out.push_back({x, row});
    x += w;
  }
  return out;
}

// "v0" or "v0, v3": the victims a robot carries.
std::string carried_list(const RobotState& s) {
  std::string out;
  for (const int v : s.carried) out += (out.empty() ? "v" : ", v") + std::to_string(v);
  return out;
}

double robot_radius_px(const RobotInfo& r, const SvgLayout& L) { return std::max(6.0, r.radius * L.scale); }
double victim_radius_px(const SvgLayout& L) { return std::max(4.0, 0.2 * L.scale); }

void tick(std::ostringstream& o, double cx, double cy, double r) {
  o << "<path d=\"M" << num(cx - 0.5 * r) << "," << num(cy) << " L" << num(cx - 0.1 * r) << "," << num(cy + 0.45 * r)
    << " L" << num(cx + 0.55 * r) << "," << num(cy - 0.45 * r)
    << "\" fill=\"none\" stroke=\"white\" stroke-width=\"2\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n";
}

void victim_marker(std::ostringstream& o, double cx, double cy, double r, HealthClass c, const std::string& attrs,
                   const std::string& title) {
  const bool delivered = c == HealthClass::delivered;
  const char* stroke = delivered ? kDeliveredRing : c == HealthClass::deceased ? "#999999" : "#333333";
  o << "<circle" << attrs << " cx=\"" << num(cx) << "\" cy=\"" << num(cy) << "\" r=\"" << num(r) << "\" fill=\""
    << health_class_colour(c) << "\" stroke=\"" << stroke << "\" stroke-width=\"" << (delivered ? "2.5" : "1.2") << "\">";
  if (!title.empty()) o << "<title>" << xml_escape(title) << "</title>";
  o << "</circle>\n";
  if (delivered) tick(o, cx, cy, r);
  if (c == HealthClass::deceased) {
    const double d = 0.5 * r;
    o << "<path d=\"M" << num(cx - d) << "," << num(cy - d) << " L" << num(cx + d) << "," << num(cy + d) << " M"
      << num(cx - d) << "," << num(cy + d) << " L" << num(cx + d) << "," << num(cy - d)
      << "\" stroke=\"#bbbbbb\" stroke-width=\"1.3\"/>\n";
  }
}

std::string macro_action_label(const Trace& tr, std::size_t r, int macro_action) {
  if (macro_action < 0) return "idle";
  const auto& names = tr.robot_types[static_cast<std::size_t>(tr.robots[r].type_index)].macro_actions;
  return names[static_cast<std::size_t>(macro_action)];
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

const char* health_class_colour(HealthClass c) {
  switch (c) {
    case HealthClass::high: return "#2ca02c";
    case HealthClass::medium: return "#f2c618";
    case HealthClass::critical: return "#d62728";
    case HealthClass::deceased: return "#000000";
    case HealthClass::delivered: return "#2ca02c";
  }
  return "#888888";
}

std::vector<RobotStyle> robot_type_styles(const Trace& tr) {
  // The first ground type keeps the UGV's blue and the first aerial type the UAV's purple;
  // every further type takes the next colour of its own.
  static const RobotStyle more[] = {{"#2ca02c", "#145214"}, {"#d35400", "#7a3000"}, {"#c0392b", "#641e16"},
                                    {"#16a085", "#0b5345"}, {"#b7950b", "#5e4c05"}, {"#7f8c8d", "#3d4444"},
                                    {"#e377c2", "#7a2a5e"}, {"#17becf", "#0a5e66"}};
  std::vector<RobotStyle> out;
  bool ground_used = false, air_used = false;
  std::size_t next = 0;
  for (const RobotTypeInfo& t : tr.robot_types) {
    if (t.ground && !ground_used) {
      out.push_back({kUgvFill, kUgvStroke});
      ground_used = true;
    } else if (!t.ground && !air_used) {
      out.push_back({kUavFill, kUavStroke});
      air_used = true;
    } else {
      out.push_back(more[next++ % std::size(more)]);
    }
  }
  return out;
}

SvgLayout layout_for(const Trace& tr) {
  SvgLayout L;
  const double w = tr.world.x1 - tr.world.x0, h = tr.world.y1 - tr.world.y0;
  L.scale = std::clamp(900.0 / w, 4.0, 80.0);
  if (h * L.scale > 700) L.scale = std::max(4.0, 700.0 / h);
  L.world_x0 = tr.world.x0;
  L.world_y1 = tr.world.y1;
  L.world_width_px = w * L.scale;
  L.world_height_px = h * L.scale;
  L.right = std::max(30.0, 760.0 - L.world_width_px);  // room for the legend on small worlds
  const std::vector<LegendSlot> slots = type_slots(tr, L.left + L.world_width_px + L.right - L.left - 52 - 10);
  L.legend_type_rows = slots.empty() ? 1 : slots.back().row + 1;
  L.bottom += 30 * L.legend_type_rows;  // health, robot types, sites, the note
  return L;
}

std::string render_background(const Trace& tr, const SvgLayout& L) {
  std::ostringstream o;
  o << "<g id=\"world\">\n";
  rect(o, L, tr.world, "#ffffff", "#222222", 2);
  // Grid of cells (skipped when too dense to see).
  const double cs = tr.cell_size;
  const double nx = (tr.world.x1 - tr.world.x0) / cs, ny = (tr.world.y1 - tr.world.y0) / cs;
  if (nx <= 200 && ny <= 200 && cs * L.scale >= 6) {
    o << "<g stroke=\"#e6e6e6\" stroke-width=\"0.7\">\n";
    for (double x = tr.world.x0 + cs; x < tr.world.x1 - 1e-9; x += cs)
      o << "<line x1=\"" << num(L.x(x)) << "\" y1=\"" << num(L.y(tr.world.y0)) << "\" x2=\"" << num(L.x(x))
        << "\" y2=\"" << num(L.y(tr.world.y1)) << "\"/>\n";
    for (double y = tr.world.y0 + cs; y < tr.world.y1 - 1e-9; y += cs)
      o << "<line x1=\"" << num(L.x(tr.world.x0)) << "\" y1=\"" << num(L.y(y)) << "\" x2=\"" << num(L.x(tr.world.x1))
        << "\" y2=\"" << num(L.y(y)) << "\"/>\n";
    o << "</g>\n";
  }
  o << "</g>\n<g id=\"sites\">\n";
  for (std::size_t i = 0; i < tr.sites.size(); ++i) {
    const SiteInfo& s = tr.sites[i];
    const std::string attrs = " class=\"site\" data-site=\"" + std::to_string(i) + "\"";
    if (s.muster)
      rect(o, L, s.rect, kMusterFill, kMusterStroke, 2.5, attrs + " stroke-dasharray=\"8 4\"");
    else
      rect(o, L, s.rect, kSiteFill, kSiteStroke, 1.5, attrs);
    const double size = std::clamp(0.32 * L.scale, 9.0, 16.0);
    const std::string label = s.muster && s.name != "muster" ? s.name + " (muster)" : s.name;
    text(o, L.x(s.rect.x0) + 3, L.y(s.rect.y1) + size + 1, size, label,
         std::string(" font-weight=\"bold\" fill=\"") + (s.muster ? kMusterStroke : "#8a4d0f") + "\"");
  }
  o << "</g>\n<g id=\"walls\">\n";
  for (const Box& w : tr.walls) rect(o, L, w, kWallFill, "#222222", 1, " class=\"wall\"");
  o << "</g>\n";
  // Axis ticks in metres along the bottom and the left.
  o << "<g id=\"axes\" fill=\"#666666\">\n";
  const double step = (tr.world.x1 - tr.world.x0) > 40 ? 10 : (tr.world.x1 - tr.world.x0) > 12 ? 5 : 1;
  for (double x = std::ceil(tr.world.x0 / step) * step; x <= tr.world.x1 + 1e-9; x += step)
    text(o, L.x(x), L.y(tr.world.y0) + 13, 10, num(x), " text-anchor=\"middle\"");
  for (double y = std::ceil(tr.world.y0 / step) * step; y <= tr.world.y1 + 1e-9; y += step)
    text(o, L.x(tr.world.x0) - 4, L.y(y) + 3.5, 10, num(y), " text-anchor=\"end\"");
  o << "</g>\n";
  return o.str();
}

std::string render_legend(const Trace& tr, const SvgLayout& L) {
  std::ostringstream o;
  const double y0 = L.top + L.world_height_px + 26;
  double x = L.left;
  const double vr = 7;
  o << "<g id=\"legend\" class=\"legend\">\n";
  text(o, x, y0 + 4, 12, "health:", " font-weight=\"bold\"");
  x += 52;
  const std::string crit = num(tr.critical_health), high = num(kHighHealth);
  const struct {
    HealthClass c;
    std::string label;
  } items[] = {{HealthClass::high, "high (h \u2265 " + high + ")"},
               {HealthClass::medium, "medium"},
               {HealthClass::critical, "critical (h < " + crit + ")"},
               {HealthClass::deceased, "deceased"},
               {HealthClass::delivered, "delivered (in the muster)"}};
  for (const auto& it : items) {
    victim_marker(o, x + vr, y0, vr, it.c, "", "");
    text(o, x + 2 * vr + 5, y0 + 4, 12, it.label);
    x += 2 * vr + 26 + 7.2 * static_cast<double>(it.label.size());
  }
  // Every robot type by name, with its own marker.
  double y1 = y0 + 30;
  x = L.left;
  text(o, x, y1 + 4, 12, "robots:", " font-weight=\"bold\"");
  const std::vector<RobotStyle> styles = robot_type_styles(tr);
  const std::vector<LegendSlot> slots = type_slots(tr, L.width() - L.left - 52 - 10);
  for (std::size_t i = 0; i < tr.robot_types.size(); ++i) {
    const RobotTypeInfo& t = tr.robot_types[i];
    const double tx = L.left + 52 + slots[i].x, ty = y1 + 30 * slots[i].row;
    o << "<g class=\"legend-type\" data-type=\"" << xml_escape(t.name) << "\" transform=\"translate(" << num(tx + 10)
      << " " << num(ty) << ")\">\n";
    robot_shape(o, t.ground, t.ground ? 8 : 9, styles[i]);
    o << "</g>\n";
    text(o, tx + 28, ty + 4, 12, type_label(t));
  }
  y1 += 30 * L.legend_type_rows;
  x = L.left + 52;
  auto swatch = [&](const char* fill, const char* stroke, const std::string& dash, const std::string& label) {
    o << "<rect x=\"" << num(x) << "\" y=\"" << num(y1 - 7) << "\" width=\"22\" height=\"14\" fill=\"" << fill
      << "\" stroke=\"" << stroke << "\" stroke-width=\"1.5\"" << dash << "/>\n";
    text(o, x + 28, y1 + 4, 12, label);
    x += 36 + 7.0 * static_cast<double>(label.size());
  };
  swatch(kMusterFill, kMusterStroke, " stroke-dasharray=\"4 2\"", "muster");
  swatch(kSiteFill, kSiteStroke, "", "victim site");
  swatch(kWallFill, "#222222", "", "wall (blocks UGVs)");
  text(o, L.left + 52, y1 + 26, 11,
       "vN = victim N; small dots on a robot = the victims it carries; RN label = robot N and its macro-action",
       " fill=\"#555555\"");
  o << "</g>\n";
  return o.str();
}

std::string render_frame(const Trace& tr, const Frame& f, const SvgLayout& L) {
  std::ostringstream o;
  const double vr = victim_radius_px(L);
  auto victim = [&](std::size_t v, double r) {
    const VictimFrame& vf = f.victims[v];
    const std::string attrs = cat(" class=\"victim\" data-victim=\"", v, "\" data-health-class=\"",
                                  health_class_name(vf.health_class), "\" data-status=\"", victim_status_name(vf.status),
                                  "\" data-health=\"", fixed(vf.health, 4), "\"");
    const std::string title = cat("v", v, ": ", victim_status_name(vf.status), ", health ", fixed(vf.health, 2), " (",
                                  health_class_name(vf.health_class), "), site ",
                                  tr.sites[static_cast<std::size_t>(tr.victims[v].site)].name);
    const double cx = L.x(vf.x), cy = L.y(vf.y);
    victim_marker(o, cx, cy, r, vf.health_class, attrs, title);
    if (vf.carrier < 0)
      text(o, cx + r + 1, cy - r + 1, std::max(8.0, 0.22 * L.scale), cat("v", v), " fill=\"#333333\"");
  };
  o << "<g id=\"victims\">\n";
  for (std::size_t v = 0; v < f.victims.size(); ++v)
    if (f.victims[v].carrier < 0) victim(v, vr);
  o << "</g>\n<g id=\"robots\">\n";
  const std::vector<RobotStyle> styles = robot_type_styles(tr);
  for (std::size_t r = 0; r < f.robots.size(); ++r) {
    const RobotInfo& info = tr.robots[r];
    const RobotState& s = f.robots[r];
    const double rp = robot_radius_px(info, L);
    const double deg = -s.heading * 180.0 / std::numbers::pi;
    o << "<g class=\"robot\" data-robot=\"" << r << "\" data-type=\"" << xml_escape(info.type) << "\" data-ground=\""
      << (info.ground ? "true" : "false") << "\" data-carrying=\"" << s.carrying << "\" data-carried=\""
      << s.carried.size() << "\" transform=\"translate(" << num(L.x(s.x)) << " " << num(L.y(s.y)) << ")\">\n<title>"
      << xml_escape(cat("R", r, " (", info.type, "): ", macro_action_label(tr, r, s.macro_action),
                        s.carried.empty() ? std::string() : cat(", carrying ", carried_list(s))))
      << "</title>\n<g transform=\"rotate(" << num(deg) << ")\">\n";
    robot_shape(o, info.ground, rp, styles[static_cast<std::size_t>(info.type_index)]);
    o << "</g>\n</g>\n";
  }
  o << "</g>\n<g id=\"carried\">\n";
  for (std::size_t v = 0; v < f.victims.size(); ++v)
    if (f.victims[v].carrier >= 0) victim(v, 0.6 * vr);
  o << "</g>\n<g id=\"robot-labels\">\n";
  for (std::size_t r = 0; r < f.robots.size(); ++r) {
    const RobotState& s = f.robots[r];
    const double rp = robot_radius_px(tr.robots[r], L);
    std::string label = cat("R", r, " ", macro_action_label(tr, r, s.macro_action));
    if (!s.carried.empty()) label += cat(" [", carried_list(s), "]");
    const double size = std::clamp(0.24 * L.scale, 8.0, 13.0);
    text(o, L.x(s.x), L.y(s.y) + rp + size + 1, size, label,
         " text-anchor=\"middle\" fill=\"#111111\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\"");
  }
  o << "</g>\n";
  return o.str();
}

std::string render_svg(const Trace& tr, double t) {
  const Frame f = frame_at(tr, t);
  const SvgLayout L = layout_for(tr);
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(L.width()) << "\" height=\"" << num(L.height())
    << "\" viewBox=\"0 0 " << num(L.width()) << " " << num(L.height()) << "\" data-time=\"" << fixed(t, 4)
    << "\" data-step=\"" << f.step << "\">\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << num(L.width()) << "\" height=\"" << num(L.height())
    << "\" fill=\"#f7f7f7\"/>\n";
  text(o, L.left, 20, 14,
       "SAR episode: scenario " + tr.scenario_name + ", seed " + std::to_string(tr.seed) + ", episode " +
           std::to_string(tr.episode),
       " font-weight=\"bold\"");
  int saved = 0, lost = 0, waiting = 0, carried = 0;
  for (const VictimFrame& v : f.victims) {
    saved += v.status == VictimStatus::delivered;
    lost += v.status == VictimStatus::dead;
    waiting += v.status == VictimStatus::waiting;
    carried += v.status == VictimStatus::carried;
  }
  text(o, L.left, 40, 12,
       "saved " + std::to_string(saved) + " \u00b7 lost " + std::to_string(lost) + " \u00b7 waiting " +
           std::to_string(waiting) + " \u00b7 carried " + std::to_string(carried) + "   (step at t = " +
           fixed(tr.steps[f.step].t, 2) + " s; poses interpolated)",
       " fill=\"#444444\"");
  text(o, L.left + L.world_width_px, 34, 22, "t = " + fixed(t, 2) + " s", " text-anchor=\"end\" font-weight=\"bold\" id=\"time-label\"");
  o << render_background(tr, L) << render_frame(tr, f, L) << render_legend(tr, L) << "</svg>\n";
  return o.str();
}

}  // namespace experiments::render
