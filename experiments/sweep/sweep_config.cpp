#include "experiments/sweep/sweep_config.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/json_input.hpp"
#include "learning/learner_registry.hpp"
#include "experiments/scenario_files.hpp"

namespace experiments {

int EvaluationSettings::eval_episodes(int K) const {
  return std::max(eval_min, static_cast<int>(std::lround(eval_fraction * K)));
}

int SweepConfig::eval_episodes(int K) const { return evaluation.eval_episodes(K); }

const GridAxis* SweepGrid::axis(const std::string& name) const {
  for (const GridAxis& a : axes)
    if (a.name == name) return &a;
  return nullptr;
}

namespace {

template <class T>
void require_distinct(const engine::JsonObject& f, const char* key, const std::vector<T>& values) {
  std::set<T> seen(values.begin(), values.end());
  if (seen.size() != values.size()) f.fail(key, "expected distinct values, got a repeated one");
}

std::vector<int> to_int(const std::vector<std::int64_t>& v) { return {v.begin(), v.end()}; }


// Names become file and folder names.
bool is_file_name(const std::string& name) {
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) return false;
  return true;
}

// parse_sweep_config's passes. Their order is fixed: later ones use earlier results (the
// algorithms use isem.select, the figures the grid and algorithms), and it decides which
// error is reported first.

void read_identity(const engine::JsonObject& top, SweepConfig& c) {
  c.name = top.string("name", 1);
  if (!is_file_name(c.name))
    top.fail("name", "expected letters, digits, '-' or '_' only (it names the output folder), got \"" + c.name + "\"");
  c.description = top.string_or("description", "", 1);
  c.scenario = top.string("scenario", 1);
  c.output_dir = top.string_or("output_dir", "results/" + c.name, 1);
}

// The numeric fields a grid axis may name: every registered learner's (their own field lists),
// then the evaluation's. evaluation.reference_episodes is not among them: the reference rows
// are shared by every cell.
struct AxisField {
  std::string section, field;
  bool integer = false;
  std::string name() const { return section + "." + field; }
};

std::vector<AxisField> axis_fields() {
  std::vector<AxisField> out;
  for (const learning::Learner* l : learning::learners())
    for (const learning::LearnerField& f : l->fields()) {
      if (f.kind != learning::LearnerField::Kind::number && f.kind != learning::LearnerField::Kind::integer) continue;
      if (std::none_of(out.begin(), out.end(), [&](const AxisField& a) { return a.name() == f.key(); }))
        out.push_back({f.section, f.name, f.kind == learning::LearnerField::Kind::integer});
    }
  out.push_back({"evaluation", "eval_fraction", false});
  for (const char* f : {"eval_min", "test_episodes", "onpolicy_episodes"}) out.push_back({"evaluation", f, true});
  return out;
}

// The grid's keys beyond rho, K, M and Q: extra axes (grid_axes.hpp).
void read_axes(const engine::JsonObject& grid, SweepGrid& g) {
  const std::vector<AxisField> fields = axis_fields();
  for (const std::string& key : grid.keys()) {
    if (key == "rho" || key == "K" || key == "M" || key == "Q") continue;
    const auto field = std::find_if(fields.begin(), fields.end(), [&](const AxisField& f) { return f.name() == key; });
    if (key == "evaluation.reference_episodes")
      grid.fail(key, "expected an axis that varies cells: the reference policies' episodes are shared by every cell "
                     "(set evaluation.reference_episodes instead)");
    if (field == fields.end()) {
      std::vector<std::string> names;
      for (const AxisField& f : fields) names.push_back(f.name());
      grid.fail(key, "expected \"rho\", \"K\", \"M\", \"Q\" or SECTION.FIELD naming a numeric field of a learner or of "
                     "the evaluation (" + engine::quoted_list(names) + "), got \"" + key + "\"");
    }
    GridAxis axis{key, field->section, field->field, field->integer, {}};
    if (axis.integer) {
      // Held as doubles: every integer up to 2^53 is exact.
      constexpr std::int64_t kExact = std::int64_t{1} << 53;
      for (std::int64_t v : grid.integers(key, -kExact, kExact)) axis.values.push_back(static_cast<double>(v));
    } else {
      axis.values = grid.numbers(key, engine::Interval::any());
    }
    require_distinct(grid, key.c_str(), axis.values);
    g.axes.push_back(std::move(axis));
  }
  // Every combination of the axes' values gets its own parsed settings: bound their number before
  // any is made, so a large grid fails with its size instead of exhausting time or memory.
  constexpr double kMaxCombinations = 4096;
  double combinations = 1;
  for (const GridAxis& a : g.axes) {
    combinations *= static_cast<double>(a.values.size());
    if (combinations > kMaxCombinations)
      grid.fail(a.name, "the extra axes have more than 4096 combinations of values; split the sweep");
  }
  std::sort(g.axes.begin(), g.axes.end(), [](const GridAxis& a, const GridAxis& b) { return a.name < b.name; });
}

void read_grid(const engine::JsonObject& top, SweepGrid& g) {
  const engine::JsonObject grid = top.object("grid");
  read_axes(grid, g);
  g.rho = grid.numbers("rho", 0.0, 1.0);
  g.K = to_int(grid.integers("K", 1, 1'000'000));
  g.M = to_int(grid.integers("M", 1, 1024));
  g.Q = to_int(grid.integers("Q", 1, 64));
  require_distinct(grid, "rho", g.rho);
  require_distinct(grid, "K", g.K);
  require_distinct(grid, "M", g.M);
  require_distinct(grid, "Q", g.Q);
}

// Every registered learner's sections, parsed once (learning/learner.hpp). A section no
// learner reads is an unknown key of the config (top.only).
std::vector<std::shared_ptr<const learning::LearnerSettings>> parse_learners(const engine::JsonObject& top) {
  return learning::parse_learners_from(top, learning::learners());
}

void read_learners(const engine::JsonObject& top, SweepConfig& c) { c.learner_settings = parse_learners(top); }

// Also reads restrict_to_initiation_sets, between the list and its distinctness check.
void read_algorithms(const engine::JsonObject& top, SweepConfig& c) {
  const engine::JsonArray list = top.array("algorithms", 1);
  const std::vector<std::string> names = config_algorithm_names();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& v = list.value(i);
    const std::string name = v.is_string() ? v.get<std::string>() : std::string();
    if (!v.is_string() || std::find(names.begin(), names.end(), name) == names.end()) {
      list.fail(i, "expected one of " + engine::quoted_list(names) + ", got " + engine::describe_json(v));
    }
    // A learner's own name selects by what its fields choose (a plain "isem": isem.select).
    const learning::Learner* learner = learning::find_learner(name);
    if (learner != nullptr) {
      const std::size_t index = static_cast<std::size_t>(
          std::find(learning::learners().begin(), learning::learners().end(), learner) - learning::learners().begin());
      c.algorithms.push_back(*algorithm_of(*learner, learner->default_selection(*c.learner_settings[index])));
    } else if (const auto a = parse_algorithm(name)) {
      c.algorithms.push_back(*a);
    } else {  // "LEARNER-SELECTION" for a learner's first selection ("isem-eq1")
      for (const auto& a : sweep_algorithms())
        if (!a.selection.empty() && a.name + "-" + a.selection == name) c.algorithms.push_back(*parse_algorithm(a.name));
    }
  }
  c.restrict_to_initiation_sets = top.boolean_or("restrict_to_initiation_sets", true);
  std::set<Algorithm> seen(c.algorithms.begin(), c.algorithms.end());
  if (seen.size() != c.algorithms.size()) top.fail("algorithms", "expected distinct algorithms");
}

void read_evaluation(const engine::JsonObject& e, EvaluationSettings& ev) {
  e.only({"eval_fraction", "eval_min", "test_episodes", "onpolicy_episodes", "reference_episodes", "estimators"});
  if (e.has("estimators")) {
    ev.estimators = e.choices("estimators", {"eq1", "wis", "wpdis", "clipped"});
    require_distinct(e, "estimators", ev.estimators);
  }
  ev.eval_fraction = e.number_or("eval_fraction", ev.eval_fraction, 0.0, 100.0);
  ev.eval_min = static_cast<int>(e.integer_or("eval_min", ev.eval_min, 1, 1'000'000));
  ev.test_episodes = static_cast<int>(e.integer_or("test_episodes", ev.test_episodes, 1, 10'000'000));
  ev.onpolicy_episodes = static_cast<int>(e.integer_or("onpolicy_episodes", ev.onpolicy_episodes, 1, 10'000'000));
  ev.reference_episodes = static_cast<int>(e.integer_or("reference_episodes", ev.reference_episodes, 1, 10'000'000));
}

// A figure's "where": each value must be one of the grid's.
void read_where(const engine::JsonObject& w, const SweepGrid& grid, FigureSpec& spec) {
  for (const std::string& key : w.keys()) {
    if (key == "rho" || key == "K" || key == "M" || key == "Q") continue;
    const GridAxis* axis = grid.axis(key);
    if (axis == nullptr) w.fail(key, "expected \"rho\", \"K\", \"M\", \"Q\" or an axis of the grid, got \"" + key + "\"");
    const double v = w.number(key);
    if (std::find(axis->values.begin(), axis->values.end(), v) == axis->values.end())
      w.fail(key, "expected a value of grid." + key);
    spec.where_axes.push_back({key, v});
  }
  std::sort(spec.where_axes.begin(), spec.where_axes.end());
  auto in_grid = [&](const char* key, double v, const auto& values) {
    if (std::find(values.begin(), values.end(), v) == values.end())
      w.fail(key, "expected a value of grid." + std::string(key));
  };
  if (w.has("rho")) in_grid("rho", *(spec.rho = w.number("rho", 0.0, 1.0)), grid.rho);
  if (w.has("K")) in_grid("K", *(spec.K = static_cast<int>(w.integer("K", 1, 1'000'000))), grid.K);
  if (w.has("M")) in_grid("M", *(spec.M = static_cast<int>(w.integer("M", 1, 1024))), grid.M);
  if (w.has("Q")) in_grid("Q", *(spec.Q = static_cast<int>(w.integer("Q", 1, 64))), grid.Q);
}

FigureSpec read_figure(const engine::JsonObject& f, const SweepConfig& c, bool has_isem, std::set<std::string>& names) {
  f.only({"name", "x", "title", "where"});
  FigureSpec spec;
  spec.name = f.string("name", 1);
  if (!is_file_name(spec.name)) f.fail("name", "expected letters, digits, '-' or '_' only (it names files)");
  if (!names.insert(spec.name).second) f.fail("name", "expected a name not used by another figure");
  {
    std::vector<std::string> names{"K", "M", "Q", "rho"};  // and the grid's extra axes
    for (const GridAxis& a : c.grid.axes) names.push_back(a.name);
    const nlohmann::json& x = f.value("x");
    if (!x.is_string() || std::find(names.begin(), names.end(), x.get<std::string>()) == names.end())
      f.fail("x", "expected one of " + engine::quoted_list(names) + ", got " + engine::describe_json(x));
    spec.x = x.get<std::string>();
  }
  spec.title = f.string_or("title", c.name + " " + spec.name, 1);
  if (spec.x == "M" && !has_isem) f.fail("x", "\"M\" needs \"isem\" among the algorithms (PoEM has no slots)");
  if (f.has("where")) read_where(f.object("where"), c.grid, spec);
  return spec;
}

void read_figures(const engine::JsonObject& top, SweepConfig& c) {
  const bool has_isem = std::any_of(c.algorithms.begin(), c.algorithms.end(), is_isem);
  if (top.has("figures")) {
    const engine::JsonArray list = top.array("figures", 1);
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) c.figures.push_back(read_figure(list.object(i), c, has_isem, names));
  } else {
    c.figures.push_back({"K", "K", c.name, {}, {}, {}, {}, {}});
  }
}

// Every combination of the extra axes' values gets its own learner and evaluation settings: the
// config's sections with the axes' values in place, parsed by the learners themselves (so a
// value out of a field's range is refused as the field would refuse it).
void read_axis_settings(const engine::JsonObject& top, SweepConfig& c) {
  const engine::JsonObject grid = top.object("grid");
  for (const GridAxis& axis : c.grid.axes) {
    if (std::none_of(c.algorithms.begin(), c.algorithms.end(), [&](Algorithm a) { return axis_applies(axis.name, a); }))
      grid.fail(axis.name, "expected an axis that an algorithm of this config reads: none of them reads section \"" +
                               axis.section + "\"");
    if (top.has(axis.section) && top.value(axis.section).is_object() && top.value(axis.section).contains(axis.field))
      grid.fail(axis.name, "expected " + axis.name + " in one place: it is also set in section \"" + axis.section + "\"");
  }
  for (const AxisValues& combination : axis_combinations(c.grid.axes)) {
    SweepConfig::AxisSettings s{combination, c.learner_settings, c.evaluation};
    if (!combination.empty()) {
      nlohmann::json sections = nlohmann::json::object();
      for (const std::string& key : top.keys())
        if (key != "grid") sections[key] = top.value(key);
      if (!sections.contains("evaluation")) sections["evaluation"] = nlohmann::json::object();
      for (const AxisValue& v : combination) {
        const GridAxis& axis = *c.grid.axis(v.name);
        nlohmann::json& section = sections[axis.section];
        if (!section.is_object()) section = nlohmann::json::object();
        section[axis.field] = axis.integer ? nlohmann::json(static_cast<std::int64_t>(v.value)) : nlohmann::json(v.value);
      }
      const engine::JsonObject with_axes(sections, top.source());
      try {
        s.learner_settings = parse_learners(with_axes);
        read_evaluation(with_axes.object("evaluation"), s.evaluation);
      } catch (const engine::InputError& e) {
        // Name the axis (the field's path) and the value that the field refused.
        grid.fail(e.path(), "the value in" + axes_text(combination) + " is refused: " + e.message());
      }
    }
    c.axis_settings.push_back(std::move(s));
  }
}

}  // namespace

SweepConfig parse_sweep_config(const nlohmann::json& json, const std::string& file) {
  SweepConfig c;
  c.file = file;
  c.source = json;
  const engine::JsonSource source{file};
  const engine::JsonObject top(json, source);
  std::vector<std::string> known{"name",        "description", "scenario", "output_dir",
                                 "grid",        "algorithms",  "repetitions", "seed",
                                 "restrict_to_initiation_sets", "evaluation",  "figures"};
  for (const learning::Learner* l : learning::learners())
    for (const std::string& section : l->sections())
      if (std::find(known.begin(), known.end(), section) == known.end()) known.push_back(section);
  for (const std::string& key : top.keys())
    if (std::find(known.begin(), known.end(), key) == known.end())
      top.fail(key, "unknown key (known keys: " + engine::quoted_list(known) + ")");
  read_identity(top, c);
  read_grid(top, c.grid);
  read_learners(top, c);
  read_algorithms(top, c);
  c.repetitions = static_cast<int>(top.integer("repetitions", 1, 10'000));
  c.seed = top.unsigned_integer("seed");
  if (top.has("evaluation")) read_evaluation(top.object("evaluation"), c.evaluation);
  read_axis_settings(top, c);
  read_figures(top, c);
  return c;
}

const learning::LearnerSettings& SweepConfig::settings_of(const learning::Learner& learner) const {
  const auto& all = learning::learners();
  const auto it = std::find(all.begin(), all.end(), &learner);
  return *learner_settings.at(static_cast<std::size_t>(it - all.begin()));
}

const learning::IsemLearnerSettings& SweepConfig::isem() const {
  return dynamic_cast<const learning::IsemLearnerSettings&>(settings_of(*learning::find_learner("isem")));
}

namespace {

const SweepConfig::AxisSettings& settings_at(const SweepConfig& c, const AxisValues& axes) {
  for (const auto& s : c.axis_settings)
    if (is_part_of(axes, s.axes)) return s;
  throw std::logic_error("no settings for the axis values" + axes_text(axes));
}

}  // namespace

const learning::LearnerSettings& SweepConfig::settings_of(const learning::Learner& learner, const AxisValues& axes) const {
  const auto& all = learning::learners();
  const auto it = std::find(all.begin(), all.end(), &learner);
  return *settings_at(*this, axes).learner_settings.at(static_cast<std::size_t>(it - all.begin()));
}

const learning::IsemLearnerSettings& SweepConfig::isem(const AxisValues& axes) const {
  return dynamic_cast<const learning::IsemLearnerSettings&>(settings_of(*learning::find_learner("isem"), axes));
}

const EvaluationSettings& SweepConfig::evaluation_of(const AxisValues& axes) const {
  return settings_at(*this, axes).evaluation;
}

SweepConfig load_sweep_config(const std::string& file) {
  SweepConfig c = parse_sweep_config(engine::read_json_file(file), file);
  c.scenario_file = resolve_config_path(file, "scenario", c.scenario, true);
  return c;
}

bool operator<(const CellKey& a, const CellKey& b) {
  return std::tie(a.rho, a.K, a.Q, a.M, a.axes, a.algorithm, a.repetition) <
         std::tie(b.rho, b.K, b.Q, b.M, b.axes, b.algorithm, b.repetition);
}

std::string to_string(const CellKey& k) {
  std::ostringstream s;
  s << algorithm_name(k.algorithm) << " rho=" << k.rho << " K=" << k.K << " M=" << k.M << " Q=" << k.Q
    << axes_text(k.axes) << " rep=" << k.repetition;
  return s.str();
}

std::vector<CellKey> enumerate_cells(const SweepConfig& c) {
  std::vector<CellKey> cells;
  const std::vector<AxisValues> combinations = axis_combinations(c.grid.axes);
  for (int rep = 0; rep < c.repetitions; ++rep)
    for (double rho : c.grid.rho)
      for (int K : c.grid.K)
        for (int Q : c.grid.Q)
          for (Algorithm a : c.algorithms)
            for (const AxisValues& axes : combinations_for(a, combinations)) {
              if (is_isem(a)) {
                for (int M : c.grid.M) cells.push_back({a, rho, K, M, Q, rep, axes});
              } else if (has_nodes(a)) {
                cells.push_back({a, rho, K, learning::poem_slots, Q, rep, axes});  // PoEM is iSEM with M = 1
              } else if (Q == c.grid.Q.front()) {
                cells.push_back({a, rho, K, 1, 1, rep, axes});  // reactive batch learners have no nodes and no slots
              }
            }
  return cells;
}

}  // namespace experiments
