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

const char* axis_name(SweepAxis a) {
  switch (a) {
    case SweepAxis::K: return "K";
    case SweepAxis::M: return "M";
    case SweepAxis::Q: return "Q";
    case SweepAxis::rho: return "rho";
  }
  return "?";
}

int SweepConfig::eval_episodes(int K) const {
  return std::max(evaluation.eval_min, static_cast<int>(std::lround(evaluation.eval_fraction * K)));
}

namespace {

template <class T>
void require_distinct(const engine::JsonObject& f, const char* key, const std::vector<T>& values) {
  std::set<T> seen(values.begin(), values.end());
  if (seen.size() != values.size()) f.fail(key, "expected distinct values, got a repeated one");
}

std::vector<int> to_int(const std::vector<std::int64_t>& v) { return {v.begin(), v.end()}; }

// "\"a\", \"b\"" (engine::quoted_list for a list known only at run time).
std::string quoted(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "\"" : ", \"") + item + "\"";
  return out;
}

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

void read_grid(const engine::JsonObject& top, SweepGrid& g) {
  const engine::JsonObject grid = top.object("grid");
  grid.only({"rho", "K", "M", "Q"});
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
void read_learners(const engine::JsonObject& top, SweepConfig& c) {
  std::vector<std::pair<std::string, engine::JsonObject>> sections;
  for (const learning::Learner* l : learning::learners())
    for (const std::string& name : l->sections())
      if (top.has(name) && std::none_of(sections.begin(), sections.end(), [&](const auto& p) { return p.first == name; }))
        sections.emplace_back(name, top.object(name));
  const learning::SectionLookup lookup = [&](std::string_view name) -> const engine::JsonObject* {
    for (const auto& [n, o] : sections)
      if (n == name) return &o;
    return nullptr;
  };
  for (const learning::Learner* l : learning::learners()) c.learner_settings.push_back(l->parse(lookup));
}

// Also reads restrict_to_initiation_sets, between the list and its distinctness check.
void read_algorithms(const engine::JsonObject& top, SweepConfig& c) {
  const engine::JsonArray list = top.array("algorithms", 1);
  const std::vector<std::string> names = config_algorithm_names();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& v = list.value(i);
    const std::string name = v.is_string() ? v.get<std::string>() : std::string();
    if (!v.is_string() || std::find(names.begin(), names.end(), name) == names.end()) {
      list.fail(i, "expected one of " + quoted(names) + ", got " + engine::describe_json(v));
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
  w.only({"rho", "K", "M", "Q"});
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
  const std::string x = f.choice("x", {"K", "M", "Q", "rho"});
  spec.x = x == "K" ? SweepAxis::K : x == "M" ? SweepAxis::M : x == "Q" ? SweepAxis::Q : SweepAxis::rho;
  spec.title = f.string_or("title", c.name + " " + spec.name, 1);
  if (spec.x == SweepAxis::M && !has_isem) f.fail("x", "\"M\" needs \"isem\" among the algorithms (PoEM has no slots)");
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
    c.figures.push_back({"K", SweepAxis::K, c.name, {}, {}, {}, {}});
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
      top.fail(key, "unknown key (known keys: " + quoted(known) + ")");
  read_identity(top, c);
  read_grid(top, c.grid);
  read_learners(top, c);
  read_algorithms(top, c);
  c.repetitions = static_cast<int>(top.integer("repetitions", 1, 10'000));
  c.seed = top.unsigned_integer("seed");
  if (top.has("evaluation")) read_evaluation(top.object("evaluation"), c.evaluation);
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

SweepConfig load_sweep_config(const std::string& file) {
  SweepConfig c = parse_sweep_config(engine::read_json_file(file), file);
  c.scenario_file = resolve_config_path(file, "scenario", c.scenario, true);
  return c;
}

bool operator<(const CellKey& a, const CellKey& b) {
  return std::tie(a.rho, a.K, a.Q, a.M, a.algorithm, a.repetition) <
         std::tie(b.rho, b.K, b.Q, b.M, b.algorithm, b.repetition);
}

std::string to_string(const CellKey& k) {
  std::ostringstream s;
  s << algorithm_name(k.algorithm) << " rho=" << k.rho << " K=" << k.K << " M=" << k.M << " Q=" << k.Q
    << " rep=" << k.repetition;
  return s.str();
}

std::vector<CellKey> enumerate_cells(const SweepConfig& c) {
  std::vector<CellKey> cells;
  for (int rep = 0; rep < c.repetitions; ++rep)
    for (double rho : c.grid.rho)
      for (int K : c.grid.K)
        for (int Q : c.grid.Q)
          for (Algorithm a : c.algorithms) {
            if (is_isem(a)) {
              for (int M : c.grid.M) cells.push_back({a, rho, K, M, Q, rep});
            } else if (has_nodes(a)) {
              cells.push_back({a, rho, K, learning::poem_slots, Q, rep});  // PoEM is iSEM with M = 1
            } else if (Q == c.grid.Q.front()) {
              cells.push_back({a, rho, K, 1, 1, rep});  // reactive batch learners have no nodes and no slots
            }
          }
  return cells;
}

}  // namespace experiments
