#include "experiments/render/html_replay.hpp"

#include <cstdio>
#include <map>
#include <stdexcept>

#include "experiments/render/svg_render.hpp"

namespace experiments::render {

using json = nlohmann::json;

namespace {

// JSON safe inside a <script> element: '<', '>' and '&' only occur inside JSON strings, where
// their \u escapes mean the same.
std::string script_json(const json& j) {
  const std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(s.size() + s.size() / 50);
  for (const char c : s) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fill_template(const char* tpl, const std::map<std::string, std::string>& values) {
  std::string out;
  const std::string t = tpl;
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = t.find("@@", pos);
    if (a == std::string::npos) break;
    const std::size_t b = t.find("@@", a + 2);
    if (b == std::string::npos) throw std::logic_error("replay template: unterminated placeholder");
    const std::string name = t.substr(a + 2, b - a - 2);
    const auto it = values.find(name);
    if (it == values.end()) throw std::logic_error("replay template: unknown placeholder " + name);
    out.append(t, pos, a - pos);
    out += it->second;
    pos = b + 2;
  }
  out.append(t, pos, std::string::npos);
  return out;
}

}  // namespace

std::string render_html(const Trace& tr) {
  const SvgLayout L = layout_for(tr);
  json colours = json::object();
  for (const HealthClass c : {HealthClass::high, HealthClass::medium, HealthClass::critical, HealthClass::deceased,
                              HealthClass::delivered})
    colours[health_class_name(c)] = health_class_colour(c);
  json styles = json::array();
  for (const RobotStyle& s : robot_type_styles(tr)) styles.push_back({{"fill", s.fill}, {"stroke", s.stroke}});
  const json config = {
      {"layout",
       {{"scale", L.scale}, {"left", L.left}, {"top", L.top}, {"world_x0", L.world_x0}, {"world_y1", L.world_y1},
        {"width", L.width()}, {"height", L.height()}}},
      {"critical_health", tr.critical_health},
      {"high_health", kHighHealth},
      {"end_time", tr.end_time()},
      {"colours", colours},
      {"type_styles", styles},
  };
  const std::string title = "macdec replay: " + tr.scenario_name + ", seed " + std::to_string(tr.seed) +
                            ", episode " + std::to_string(tr.episode);
  char size[64];
  std::snprintf(size, sizeof size, "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.2f %.2f\"", L.width(), L.height(),
                L.width(), L.height());
  return fill_template(replay_template(), {{"TITLE", xml_escape(title)},
                                           {"SVG_SIZE", size},
                                           {"STATIC_SVG", render_background(tr, L) + render_legend(tr, L)},
                                           {"TRACE_JSON", script_json(tr.document)},
                                           {"CONFIG_JSON", script_json(config)}});
}

}  // namespace experiments::render
