#include "experiments/sweep/grid_axes.hpp"

#include "engine/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace experiments {

std::string axis_section(const std::string& name) {
  const auto dot = name.find('.');
  return dot == std::string::npos ? std::string() : name.substr(0, dot);
}

bool axis_applies(const std::string& name, Algorithm a) {
  const std::string section = axis_section(name);
  if (section == "evaluation") return true;
  const std::vector<std::string> sections = learner_of(a).sections();
  return std::find(sections.begin(), sections.end(), section) != sections.end();
}

AxisValues axes_for(Algorithm a, const AxisValues& all) {
  AxisValues out;
  for (const AxisValue& v : all)
    if (axis_applies(v.name, a)) out.push_back(v);
  return out;
}

namespace {

std::vector<AxisValues> product(const std::vector<std::pair<std::string, std::vector<double>>>& axes) {
  std::vector<AxisValues> out{AxisValues{}};
  for (const auto& [name, values] : axes) {
    std::vector<AxisValues> next;
    for (const AxisValues& prefix : out)
      for (double v : values) {
        AxisValues c = prefix;
        c.push_back({name, v});
        next.push_back(std::move(c));
      }
    out = std::move(next);
  }
  for (AxisValues& c : out) std::sort(c.begin(), c.end());
  return out;
}

}  // namespace

std::vector<AxisValues> axis_combinations(const std::vector<GridAxis>& axes) {
  std::vector<std::pair<std::string, std::vector<double>>> named;
  for (const GridAxis& a : axes) named.emplace_back(a.name, a.values);
  return product(named);
}

std::vector<AxisValues> combinations_for(Algorithm a, const std::vector<AxisValues>& combinations) {
  std::vector<AxisValues> out;
  for (const AxisValues& c : combinations) {
    AxisValues mine = axes_for(a, c);
    if (std::find(out.begin(), out.end(), mine) == out.end()) out.push_back(std::move(mine));
  }
  return out;
}

bool is_part_of(const AxisValues& some, const AxisValues& all) {
  return std::all_of(some.begin(), some.end(),
                     [&](const AxisValue& v) { return std::find(all.begin(), all.end(), v) != all.end(); });
}

std::vector<AxisValues> combinations_in(const std::vector<AxisValues>& present) {
  std::map<std::string, std::set<double>> seen;
  for (const AxisValues& axes : present)
    for (const AxisValue& v : axes) seen[v.name].insert(v.value);
  std::vector<std::pair<std::string, std::vector<double>>> named;
  for (const auto& [name, values] : seen) named.emplace_back(name, std::vector<double>(values.begin(), values.end()));
  return product(named);
}

std::string axes_text(const AxisValues& axes) {
  std::ostringstream s;
  for (const AxisValue& v : axes) s << " " << v.name << "=" << engine::format_number(v.value);  // distinct values, distinct texts
  return s.str();
}

nlohmann::json axes_json(const AxisValues& axes) {
  nlohmann::json out = nlohmann::json::object();
  for (const AxisValue& v : axes) {
    // Counts stay integers in the JSON, as the learners' own fields are written.
    if (std::nearbyint(v.value) == v.value && std::abs(v.value) < 9.0e15)
      out[v.name] = static_cast<std::int64_t>(v.value);
    else
      out[v.name] = v.value;
  }
  return out;
}

const AxisValue* find_axis(const AxisValues& axes, const std::string& name) {
  for (const AxisValue& v : axes)
    if (v.name == name) return &v;
  return nullptr;
}

}  // namespace experiments
