#include "experiments/sweep/sweep_config.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/json_input.hpp"
#include "experiments/scenario_files.hpp"

namespace experiments {

namespace {
struct AlgorithmInfo {
  Algorithm algorithm;
  const char* name;
  const char* selection;
};
constexpr AlgorithmInfo kAlgorithms[] = {
    {Algorithm::poem, "poem", ""},
    {Algorithm::isem, "isem", "eq1"},
    {Algorithm::frequency, "frequency", ""},
    {Algorithm::isem_wis, "isem-wis", "wis"},
    {Algorithm::isem_wpdis, "isem-wpdis", "wpdis"},
    {Algorithm::isem_clipped, "isem-clipped", "clipped"},
    {Algorithm::isem_rollouts, "isem-rollouts", "rollouts"},
};
const AlgorithmInfo& info(Algorithm a) {
  for (const auto& i : kAlgorithms)
    if (i.algorithm == a) return i;
  return kAlgorithms[0];
}
}  // namespace

const char* algorithm_name(Algorithm a) { return info(a).name; }
const char* selection_name(Algorithm a) { return info(a).selection; }
bool is_isem(Algorithm a) { return *info(a).selection != 0; }
bool has_nodes(Algorithm a) { return a != Algorithm::frequency; }

std::optional<Algorithm> parse_algorithm(const std::string& name) {
  for (const auto& i : kAlgorithms)
    if (name == i.name) return i.algorithm;
  return std::nullopt;
}

std::optional<Algorithm> isem_selecting_by(const std::string& selection) {
  for (const auto& i : kAlgorithms)
    if (selection == i.selection) return i.algorithm;
  return std::nullopt;
}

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

void read_isem(const engine::JsonObject& s, IsemSettings& isem) {
  s.only({"epsilon", "epsilon_mode", "t_max", "select", "rollout_episodes"});
  isem.epsilon = s.number_or("epsilon", isem.epsilon, 0.0, 1e9);
  if (s.has("epsilon_mode")) isem.epsilon_mode = s.choice("epsilon_mode", {"absolute", "relative"});
  isem.t_max = static_cast<int>(s.integer_or("t_max", isem.t_max, 1, 10'000));
  if (s.has("select")) isem.select = s.choice("select", {"eq1", "wis", "wpdis", "clipped", "rollouts"});
  isem.rollout_episodes = static_cast<int>(s.integer_or("rollout_episodes", isem.rollout_episodes, 1, 1'000'000));
}

// Also reads restrict_to_initiation_sets, between the list and its distinctness check.
void read_algorithms(const engine::JsonObject& top, SweepConfig& c) {
  for (const auto& a : top.choices("algorithms", {"poem", "isem", "frequency", "isem-eq1", "isem-wis", "isem-wpdis",
                                                  "isem-clipped", "isem-rollouts"}))
    c.algorithms.push_back(a == "isem" ? *isem_selecting_by(c.isem.select)
                           : a == "isem-eq1" ? Algorithm::isem
                                             : *parse_algorithm(a));
  c.restrict_to_initiation_sets = top.boolean_or("restrict_to_initiation_sets", true);
  std::set<Algorithm> seen(c.algorithms.begin(), c.algorithms.end());
  if (seen.size() != c.algorithms.size()) top.fail("algorithms", "expected distinct algorithms");
}

void read_poem(const engine::JsonObject& p, PoemSettings& poem) {
  p.only({"tolerance", "max_iterations", "weights", "weight_clip", "temper", "temper_schedule", "temper_iterations",
          "prior"});
  poem.tolerance = p.number_or("tolerance", poem.tolerance, 0.0, 1.0);
  if (!(poem.tolerance > 0.0)) p.fail("tolerance", "expected a positive number");
  poem.max_iterations = static_cast<int>(p.integer_or("max_iterations", poem.max_iterations, 1, 100'000));
  if (p.has("weights")) poem.weights = p.choice("weights", {"paper", "clipped", "none"});
  if (p.has("weight_clip")) {
    if (poem.weights != "clipped") p.fail("weight_clip", "expected only with \"weights\": \"clipped\"");
    poem.weight_clip = p.number("weight_clip", 0.0, 1e308);
    if (!(*poem.weight_clip > 0.0)) p.fail("weight_clip", "expected a positive number");
  }
  poem.temper = p.number_or("temper", poem.temper, 0.0, 1.0);
  if (!(poem.temper > 0.0)) p.fail("temper", "expected a number in (0, 1]");
  if (p.has("temper_schedule")) poem.temper_schedule = p.choice("temper_schedule", {"constant", "geometric"});
  poem.temper_iterations =
      static_cast<int>(p.integer_or("temper_iterations", poem.temper_iterations, 0, poem.max_iterations - 1));
  if ((poem.temper_schedule == "geometric") != (poem.temper_iterations > 0))
    p.fail("temper_iterations", "expected >= 1 with \"temper_schedule\": \"geometric\" and 0 (or absent) otherwise");
  poem.prior = p.number_or("prior", poem.prior, 0.0, 1e9);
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
  top.only({"name", "description", "scenario", "output_dir", "grid", "algorithms", "repetitions", "seed",
            "restrict_to_initiation_sets", "poem", "isem", "evaluation", "figures"});
  read_identity(top, c);
  read_grid(top, c.grid);
  if (top.has("isem")) read_isem(top.object("isem"), c.isem);
  read_algorithms(top, c);
  c.repetitions = static_cast<int>(top.integer("repetitions", 1, 10'000));
  c.seed = top.unsigned_integer("seed");
  if (top.has("poem")) read_poem(top.object("poem"), c.poem);
  if (top.has("evaluation")) read_evaluation(top.object("evaluation"), c.evaluation);
  read_figures(top, c);
  return c;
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
            if (a == Algorithm::poem) {
              cells.push_back({a, rho, K, learning::poem_slots, Q, rep});  // PoEM is iSEM with M = 1
            } else if (is_isem(a)) {
              for (int M : c.grid.M) cells.push_back({a, rho, K, M, Q, rep});
            } else if (Q == c.grid.Q.front()) {
              cells.push_back({a, rho, K, 1, 1, rep});  // the baseline is reactive and has no slots
            }
          }
  return cells;
}

}  // namespace experiments
