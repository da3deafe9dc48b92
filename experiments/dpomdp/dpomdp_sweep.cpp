#include "experiments/dpomdp/dpomdp_sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "engine/io/atomic_file.hpp"
#include "engine/random_stream.hpp"
#include "engine/io/text_file.hpp"
#include "experiments/dpomdp/dpomdp_episode_source.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "experiments/scenario_files.hpp"
#include "engine/json_input.hpp"
#include "experiments/statistics.hpp"
#include "learning/defaults.hpp"
#include "learning/estimators.hpp"
#include "learning/learner_registry.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"

namespace experiments::dpomdp {

namespace {

const learning::Learner& registered(std::string_view name) {
  const learning::Learner* l = learning::find_learner(name);
  if (l == nullptr) throw std::logic_error("learner " + std::string(name) + " is not registered");
  return *l;
}


// "learners": registered learners beyond PoEM and iSEM (those two are the M axis), each once;
// kept in the registry's order, which orders the records.
std::vector<const learning::Learner*> read_learner_list(const engine::JsonObject& root) {
  std::vector<const learning::Learner*> out;
  if (!root.has("learners")) return out;
  const engine::JsonArray list = root.array("learners", 1);
  std::vector<std::string> allowed;
  for (const learning::Learner* l : learning::learners())
    if (l->name() != "poem" && l->name() != "isem") allowed.push_back(l->name());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& v = list.value(i);
    const std::string at = root.key_path("learners") + "[" + std::to_string(i) + "]";
    const learning::Learner* l = v.is_string() ? learning::find_learner(v.get<std::string>()) : nullptr;
    if (l == nullptr || l->name() == "poem" || l->name() == "isem")
      root.source().fail(at, "expected one of " + engine::quoted_list(allowed) + " (PoEM and iSEM are the M axis), got " +
                                 engine::one_line(v.dump(), 80));
    if (std::find(out.begin(), out.end(), l) != out.end())
      root.source().fail(at, "\"" + l->name() + "\" is named twice");
    out.push_back(l);
  }
  std::sort(out.begin(), out.end(), [](const learning::Learner* a, const learning::Learner* b) {
    const auto& all = learning::learners();
    return std::find(all.begin(), all.end(), a) < std::find(all.begin(), all.end(), b);
  });
  return out;
}

}  // namespace

std::string SweepAlgorithm::name() const { return learner->name(); }

std::string SweepAlgorithm::label() const {
  if (learner->name() == "poem") return "PoEM";
  if (learner->name() == "isem") return "iSEM M=" + std::to_string(slots);
  return learner->label() + (learner->beyond_paper() ? " (beyond the paper)" : "");
}

std::vector<SweepAlgorithm> cell_algorithms(const SweepConfig& config, int Q) {
  std::vector<SweepAlgorithm> out;
  for (int M : config.M) out.push_back({&registered(M == 1 ? "poem" : "isem"), M});
  for (const learning::Learner* l : config.learners)
    if (l->has_nodes() || Q == 1) out.push_back({l, 0});
  return out;
}

SweepConfig load_sweep_config(const std::string& file) {
  SweepConfig c;
  c.raw = engine::read_json_file(file);
  const engine::JsonSource source{file};
  const engine::JsonObject root(c.raw, source);
  c.learners = read_learner_list(root);
  // The sections of PoEM, iSEM and the named learners; any other key is an error (a section of a
  // learner that is not named would be ignored silently).
  std::vector<const learning::Learner*> used{&registered("poem"), &registered("isem")};
  used.insert(used.end(), c.learners.begin(), c.learners.end());
  std::vector<std::string> known{"name", "description", "output_dir", "problems", "Q", "K", "M", "repetitions",
                                 "seed", "evaluation", "learners"};
  for (const learning::Learner* l : used)
    for (const std::string& section : l->sections())
      if (std::find(known.begin(), known.end(), section) == known.end()) known.push_back(section);
  for (const std::string& key : root.keys())
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string hint;
      for (const learning::Learner* l : learning::learners())
        for (const std::string& section : l->sections())
          if (section == key && hint.empty()) hint = " (\"" + key + "\" is read by \"" + l->name() + "\": name it in \"learners\")";
      root.fail(key, "unknown key" + hint + " (known keys: " + engine::quoted_list(known) + ")");
    }
  c.name = root.string("name", 1);
  c.description = root.string_or("description", "", 1);
  c.output_dir = root.string_or("output_dir", "results/" + c.name, 1);
  const engine::JsonArray problems = root.array("problems", 1);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const engine::JsonObject p = problems.object(i);
    p.only({"name", "file", "discount", "horizon", "references"});
    SweepProblem sp;
    sp.name = p.string("name", 1);
    sp.file = p.string("file", 1);
    sp.path = resolve_config_path(file, p.key_path("file"), sp.file, false);
    sp.discount = p.number("discount", 1e-9, 1.0 - 1e-12);
    sp.horizon = static_cast<int>(p.integer("horizon", 1, 100000));
    if (p.has("references")) {
      const engine::JsonArray references = p.array("references");
      for (std::size_t k = 0; k < references.size(); ++k) {
        const engine::JsonObject r = references.object(k);
        r.only({"nodes", "horizon", "discount", "value", "source"});
        ReferenceValue ref;
        ref.nodes = static_cast<int>(r.integer_or("nodes", 0, 0, 1000));
        ref.horizon = static_cast<int>(r.integer_or("horizon", 0, 0, 100000));
        ref.discount = r.number_or("discount", sp.discount, 1e-9, ref.horizon == 0 ? 1.0 - 1e-12 : 1.0);
        ref.value = r.number("value", -1e12, 1e12);
        ref.source = r.string("source", 1);
        sp.references.push_back(std::move(ref));
      }
    }
    c.problems.push_back(std::move(sp));
  }
  for (auto [key, out] : {std::pair{"Q", &c.Q}, std::pair{"K", &c.K}, std::pair{"M", &c.M}})
    for (auto v : root.integers(key, 1, 1000000)) out->push_back(static_cast<int>(v));
  if (std::find(c.M.begin(), c.M.end(), 1) == c.M.end())
    root.fail("M", "expected a list that contains 1 (PoEM, the baseline of the claims)");
  c.repetitions = static_cast<int>(root.integer("repetitions", 2, 1000));
  c.seed = root.unsigned_integer("seed");
  if (root.has("evaluation")) {
    const auto e = root.object("evaluation");
    e.only({"eval_min", "eval_fraction", "test_episodes"});
    c.eval_min = static_cast<std::size_t>(e.integer_or("eval_min", 25, 1, 10000000));
    c.eval_fraction = e.number_or("eval_fraction", 0.25, 0.0, 100.0);
    c.test_episodes = static_cast<std::size_t>(e.integer_or("test_episodes", 1000, 1, 10000000));
  }
  // Each learner's fields, parsed once by the learner itself (learning/learner.hpp).
  const auto settings = learning::parse_learners_from(root, used);
  for (std::size_t i = 0; i < used.size(); ++i) c.settings[used[i]->name()] = settings[i];
  return c;
}

namespace {

struct Record {
  std::string problem;
  std::string algorithm;  // the learner's name
  int Q = 0, K = 0, M = 0, repetition = 0;  // M: iSEM's slots (1 for PoEM, 0 for the other learners)
  std::optional<std::uint64_t> simulated_episodes;  // learners that use the simulator
  double exact_infinite = 0.0, exact_horizon = 0.0, offpolicy_test = 0.0, test_ess = 0.0, eval_value = 0.0;
  // Every estimator of docs/estimators.md on D_test, per-step time; NaN where undefined.
  std::map<std::string, double> estimates;
  std::vector<double> at_references;  // exact value at each reference's horizon and discount
  int isem_iterations = 0, poem_iterations = 0;
  double seconds = 0.0;
};

// A cell's repetitions: exact values (infinite and finite horizon), eq. 1 on D_test, its error
// against V_H, and the ESS.
struct CellSummary {
  experiments::Statistic exact_infinite, exact_horizon, offpolicy, bias, ess;
};

std::vector<double> column(const std::vector<const Record*>& rs, double Record::*field) {
  std::vector<double> v;
  for (const auto* r : rs) v.push_back(r->*field);
  return v;
}

CellSummary summarize_cell(const std::vector<const Record*>& rs) {
  std::vector<double> bias;
  for (const auto* r : rs) bias.push_back(r->offpolicy_test - r->exact_horizon);
  return {summarize(column(rs, &Record::exact_infinite)), summarize(column(rs, &Record::exact_horizon)),
          summarize(column(rs, &Record::offpolicy_test)), summarize(bias), summarize(column(rs, &Record::test_ess))};
}

nlohmann::json estimates_json(const Record& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, v] : r.estimates) j[name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json to_json(const Record& r) {
  return {{"problem", r.problem},
          {"Q", r.Q},
          {"K", r.K},
          {"M", r.M},
          {"algorithm", r.algorithm},
          {"repetition", r.repetition},
          {"exact_infinite", r.exact_infinite},
          {"exact_horizon", r.exact_horizon},
          {"offpolicy_test", r.offpolicy_test},
          {"offpolicy_bias", r.offpolicy_test - r.exact_horizon},
          {"test_ess", r.test_ess},
          {"estimates", estimates_json(r)},
          {"reference_values", r.at_references},
          {"eval_value", r.eval_value},
          {"isem_iterations", r.isem_iterations},
          {"poem_iterations", r.poem_iterations},
          {"seconds", r.seconds}};
}

nlohmann::json record_json(const Record& r) {
  nlohmann::json j = to_json(r);
  if (r.simulated_episodes) j["simulated_episodes"] = *r.simulated_episodes;
  return j;
}

std::string fmt(double v, int digits = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// Welch's t of mean(a) - mean(b) (experiments/statistics.hpp) and its floored Welch-Satterthwaite
// degrees of freedom.
std::pair<double, int> welch(const std::vector<double>& a, const std::vector<double>& b) {
  const experiments::TTest w = experiments::welch_t(b, a);
  return {w.t, std::max(1, static_cast<int>(std::floor(w.df)))};
}

// problem, Q, K, the learner's place in the registry, M: PoEM, then iSEM by M, then the others.
using CellKey = std::tuple<std::string, int, int, int, int>;

int registry_index(const std::string& name) {
  const auto& all = learning::learners();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i]->name() == name) return static_cast<int>(i);
  return -1;
}

CellKey key_of(const std::string& problem, int Q, int K, const SweepAlgorithm& a) {
  return {problem, Q, K, registry_index(a.name()), a.slots};
}

CellKey key_of(const Record& r) { return {r.problem, r.Q, r.K, registry_index(r.algorithm), r.M}; }

SweepAlgorithm algorithm_of(const CellKey& key) {
  return {learning::learners().at(static_cast<std::size_t>(std::get<3>(key))), std::get<4>(key)};
}

// The label of a cell's learner in tables: a simulating learner's mean simulated episodes beside it.
std::string cell_label(const SweepAlgorithm& a, const std::vector<const Record*>& rs) {
  std::string label = a.label();
  if (!rs.empty() && rs.front()->simulated_episodes) {
    double sum = 0.0;
    for (const auto* r : rs) sum += static_cast<double>(r->simulated_episodes.value_or(0));
    label += " [simulated episodes " + fmt(sum / static_cast<double>(rs.size()), 0) + "]";
  }
  return label;
}

// A cell's learners in the tables' order: PoEM, iSEM by increasing M, then the others.
std::vector<SweepAlgorithm> sorted_algorithms(const SweepConfig& config, int Q) {
  std::vector<SweepAlgorithm> a = cell_algorithms(config, Q);
  std::stable_sort(a.begin(), a.end(), [](const SweepAlgorithm& x, const SweepAlgorithm& y) {
    return std::pair{registry_index(x.name()), x.slots} < std::pair{registry_index(y.name()), y.slots};
  });
  return a;
}

std::map<CellKey, std::vector<const Record*>> cells_of(const std::vector<Record>& records) {
  std::map<CellKey, std::vector<const Record*>> cells;
  for (const auto& r : records) cells[key_of(r)].push_back(&r);
  return cells;
}

// One table per reference value of the problem: the learned controllers' exact values at the
// reference's horizon and discount beside it. For an optimum over all policies, a learned
// controller above it would be an error of the evaluation or of the problem file: counted.
std::string references_report(const SweepProblem& p, const SweepConfig& config,
                              const std::map<CellKey, std::vector<const Record*>>& cells) {
  std::string out;
  for (std::size_t i = 0; i < p.references.size(); ++i) {
    const auto& ref = p.references[i];
    out += "\nReference: " + fmt(ref.value) + " = " +
           (ref.nodes == 0 ? std::string("the optimum over all policies") : "a controller with |Q| = " + std::to_string(ref.nodes)) +
           ", " + (ref.horizon == 0 ? std::string("infinite horizon") : "horizon " + std::to_string(ref.horizon)) +
           ", discount " + fmt(ref.discount, 2) + " (" + ref.source + ").\n\n" +
           "| K | \\|Q\\| | algorithm | learned, mean +- sd | best learned | reference - best |\n|---|---|---|---|---|---|\n";
    int above = 0, controllers = 0;
    for (int K : config.K)
      for (int Q : config.Q)
        for (const SweepAlgorithm& a : sorted_algorithms(config, Q)) {
          const auto it = cells.find(key_of(p.name, Q, K, a));
          if (it == cells.end()) continue;
          std::vector<double> v;
          for (const auto* r : it->second) v.push_back(r->at_references[i]);
          const auto s = summarize(v);
          const double best = *std::max_element(v.begin(), v.end());
          for (double x : v) above += x > ref.value + 1e-6 * std::max(1.0, std::abs(ref.value));
          controllers += static_cast<int>(v.size());
          out += "| " + std::to_string(K) + " | " + std::to_string(Q) + " | " + cell_label(a, it->second) + " | " +
                 fmt(s.mean) + " +- " +
                 fmt(s.sd) + " | " + fmt(best) + " | " + fmt(ref.value - best) + " |\n";
        }
    out += "\n" + std::to_string(above) + " of " + std::to_string(controllers) +
           " learned controllers are above the reference" +
           (ref.nodes == 0 ? std::string(" (an optimum: must be 0).\n") : std::string(".\n"));
  }
  return out;
}

// One repetition's datasets: independent seeds for D_train, D_eval and D_test; the K-episode
// training set is the first K episodes of the largest one, likewise D_eval.
struct RepetitionData {
  std::map<int, learning::LearningData> train, eval;  // by K
  learning::LearningData test;
};

RepetitionData collect_repetition(const SweepConfig& config, std::size_t pi, const models::dpomdp::Model& model,
                                  int rep, engine::ThreadPool& pool) {
  const auto& problem = config.problems[pi];
  auto data = [&](std::size_t episodes, std::uint64_t purpose) {
    CollectOptions o;
    o.horizon = problem.horizon;
    o.discount = problem.discount;
    o.episodes = episodes;
    o.seed = engine::derive_seed(config.seed, std::vector<std::uint64_t>{pi, static_cast<std::uint64_t>(rep), purpose});
    return collect_dataset(model, o, pool);
  };
  const int maxK = *std::max_element(config.K.begin(), config.K.end());
  const learning::Dataset train_all = data(static_cast<std::size_t>(maxK), 0);
  const std::size_t eval_max =
      std::max(config.eval_min, static_cast<std::size_t>(std::ceil(config.eval_fraction * maxK)));
  const learning::Dataset eval_all = data(eval_max, 1);
  RepetitionData out;
  out.test = learning::prepare(data(config.test_episodes, 2));
  for (int K : config.K) {
    out.train.emplace(K, learning::prepare(learning::slice(train_all, 0, static_cast<std::size_t>(K))));
    const std::size_t ne = std::max(config.eval_min, static_cast<std::size_t>(std::ceil(config.eval_fraction * K)));
    out.eval.emplace(K, learning::prepare(learning::slice(eval_all, 0, ne)));
  }
  return out;
}

// Learns one cell's controller with its learner (learning/learner.hpp) and evaluates it exactly
// and off-policy. Seeds: iSEM's slot streams as before (the same for every M, so slot i's start at
// iteration t is the same in all of them); selection by rollouts and a simulating learner's own
// episodes each from a purpose of their own (4 and 5), disjoint from the datasets' (0-2).
Record learn_cell(const SweepConfig& config, std::size_t pi, const models::dpomdp::Model& model, int rep, int K, int Q,
                  const SweepAlgorithm& algorithm, const RepetitionData& data, engine::ThreadPool& pool) {
  using Clock = std::chrono::steady_clock;
  const auto& problem = config.problems[pi];
  const learning::LearningData& train = data.train.at(K);
  const learning::LearningData& eval = data.eval.at(K);
  const learning::LearningData& test = data.test;
  const auto t0 = Clock::now();
  auto seed = [&](std::uint64_t purpose) {
    return engine::derive_seed(config.seed, std::vector<std::uint64_t>{pi, static_cast<std::uint64_t>(rep), purpose,
                                                                       static_cast<std::uint64_t>(K),
                                                                       static_cast<std::uint64_t>(Q)});
  };
  const learning::Learner& learner = *algorithm.learner;
  const learning::LearnerSettings& settings = *config.settings.at(learner.name());
  const DpomdpEpisodeSource simulator(model, problem.horizon, problem.discount);
  learning::LearnerRun run;
  run.train = &train;
  run.eval = &eval;
  run.nodes = {Q};
  run.slots = algorithm.slots > 0 ? algorithm.slots : 1;
  run.seeds.learning = seed(3);
  run.seeds.rollouts = seed(4);
  run.seeds.simulation = seed(5);
  run.pool = &pool;
  if (learner.needs_simulator()) run.simulator = &simulator;
  run.rollout_return = learning::rollout_mean_return(simulator, pool);  // iSEM's selection by rollouts
  learning::LearnerResult result = learner.learn(settings, run);
  result.controller.scenario_hash = model.hash;
  Record r;
  r.problem = problem.name;
  r.algorithm = learner.name();
  r.Q = Q;
  r.K = K;
  r.M = algorithm.slots;
  r.repetition = rep;
  if (learner.needs_simulator() || result.simulated_episodes > 0) r.simulated_episodes = result.simulated_episodes;
  const learning::JointController& learned = result.controller;
  r.exact_infinite = exact_value(model, learned, problem.discount, 0).value;
  r.exact_horizon = exact_value(model, learned, problem.discount, problem.horizon).value;
  for (const auto& ref : problem.references)
    r.at_references.push_back(exact_value(model, learned, ref.discount, ref.horizon).value);
  const auto v = learning::evaluate_off_policy(test, learned);
  r.offpolicy_test = v.value / problem.discount;  // rewards at t + 1: rescale to per-step time
  r.test_ess = v.effective_sample_size;
  for (const auto& e : learning::estimate(test, learned, learning::all_estimators()))
    r.estimates[std::string(learning::estimator_name(e.estimator))] =
        e.defined ? e.value / problem.discount : std::nan("");
  // The learner's own score on D_eval, or eq. 1 on D_eval for learners that compute none.
  r.eval_value =
      (result.eval_value ? *result.eval_value : learning::evaluate_off_policy(eval, learned).value) / problem.discount;
  r.isem_iterations = result.isem_iterations;
  r.poem_iterations = result.poem_iterations;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

// summary.csv and summary.json: mean, sd, se and n per cell.
void write_summary(const std::filesystem::path& dir, const std::map<CellKey, std::vector<const Record*>>& cells) {
  std::string csv =
      "problem,Q,K,M,algorithm,n,exact_mean,exact_sd,exact_se,exact_horizon_mean,exact_horizon_sd,offpolicy_mean,"
      "offpolicy_sd,bias_mean,bias_sd,test_ess_mean,simulated_episodes_mean\n";
  nlohmann::json summary = nlohmann::json::array();
  for (const auto& [key, rs] : cells) {
    const auto& [problem, Q, K, order, M] = key;
    const std::string algorithm = algorithm_of(key).name();
    const auto [ex, eh, off, b, ess] = summarize_cell(rs);
    double simulated = 0.0;
    for (const auto* r : rs) simulated += static_cast<double>(r->simulated_episodes.value_or(0)) / static_cast<double>(rs.size());
    std::ostringstream line;
    line.precision(10);
    line << problem << "," << Q << "," << K << "," << M << "," << algorithm << "," << ex.n << ","
         << ex.mean << "," << ex.sd << "," << ex.se << "," << eh.mean << "," << eh.sd << "," << off.mean << "," << off.sd
         << "," << b.mean << "," << b.sd << "," << ess.mean << "," << simulated << "\n";
    csv += line.str();
    summary.push_back({{"problem", problem}, {"Q", Q}, {"K", K}, {"M", M}, {"algorithm", algorithm},
                       {"exact_infinite", experiments::to_json(ex)}, {"exact_horizon", experiments::to_json(eh)},
                       {"offpolicy_test", experiments::to_json(off)}, {"offpolicy_bias", experiments::to_json(b)},
                       {"test_ess", experiments::to_json(ess)}, {"simulated_episodes_mean", simulated}});
  }
  engine::write_file_atomically(dir / "summary.csv", csv);
  engine::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
}

// The estimators against the exact value (the one place the truth is known exactly): per
// problem, the error estimate - V_H over every learned controller where the estimate is defined.
// Returns the markdown table and the CSV text.
std::pair<std::string, std::string> estimator_tables(const std::vector<Record>& records) {
  std::string estimators_md =
      "| problem | estimator | controllers | undefined | bias (mean error) | sd of the error | RMSE |\n"
      "|---|---|---|---|---|---|---|\n";
  std::string estimators_csv = "problem,estimator,controllers,undefined,bias,error_sd,rmse\n";
  std::map<std::string, std::vector<const Record*>> by_problem;
  for (const auto& r : records) by_problem[r.problem].push_back(&r);
  for (const auto& [problem, rs] : by_problem)
    for (const auto e : learning::all_estimators()) {
      const std::string name(learning::estimator_name(e));
      std::vector<double> errors;
      double squares = 0.0;
      for (const auto* r : rs)
        if (const double v = r->estimates.at(name); std::isfinite(v)) {
          errors.push_back(v - r->exact_horizon);
          squares += errors.back() * errors.back();
        }
      const auto err = summarize(errors);
      const double rmse = errors.empty() ? std::nan("") : std::sqrt(squares / static_cast<double>(errors.size()));
      const std::size_t undefined = rs.size() - errors.size();
      estimators_md += "| " + problem + " | " + name + " | " + std::to_string(rs.size()) + " | " + std::to_string(undefined) +
                       " | " + (errors.empty() ? "n/a" : fmt(err.mean)) + " | " + (errors.empty() ? "n/a" : fmt(err.sd)) +
                       " | " + (errors.empty() ? "n/a" : fmt(rmse)) + " |\n";
      std::ostringstream line;
      line.precision(10);
      line << problem << "," << name << "," << rs.size() << "," << undefined << "," << err.mean << "," << err.sd << ","
           << rmse << "\n";
      estimators_csv += line.str();
    }
  return {estimators_md, estimators_csv};
}

// A one-sided paired comparison over repetitions, d = v - base: supported when t > t_0.95(n - 1).
struct PairedClaim {
  double mean_d = 0.0, t = 0.0, critical = 0.0;
  bool supported = false;
  // "mean d | t (crit) | verdict", three cells of a claims table.
  std::string cells() const {
    return fmt(mean_d) + " | " + fmt(t, 2) + " (" + fmt(critical, 2) + ") | " + (supported ? "supported" : "not supported");
  }
};

PairedClaim beats(const std::vector<double>& v, const std::vector<double>& base) {
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = v[i] - base[i];
  const auto s = summarize(d);
  PairedClaim c;
  c.mean_d = s.mean;
  c.t = experiments::paired_t(d).t;
  c.critical = experiments::t_critical_95(static_cast<int>(s.n) - 1);
  c.supported = c.t > c.critical;
  return c;
}

// claims.md: iSEM's claims on exact (infinite-horizon) values, per (problem, Q, K), each larger
// M against PoEM.
std::string claims_text(const SweepConfig& config, std::map<CellKey, std::vector<const Record*>>& cells) {
  std::string claims = "# iSEM's claims on exact values (" + config.name + ")\n\n";
  claims +=
      "Values are exact infinite-horizon discounted values of the learned controllers (not estimates).\n"
      "Rules (one-sided, 5%, n = " + std::to_string(config.repetitions) + " repetitions per cell):\n\n"
      "- **C1, iSEM beats PoEM at the same K**: paired t over repetitions (the same datasets and the same first\n"
      "  start in both) of d = V(iSEM, M) - V(PoEM); supported when t > t_0.95(n - 1).\n"
      "- **C2, spread shrinks with M**: the sample standard deviation over repetitions does not increase from one\n"
      "  M to the next larger M (descriptive, no test).\n"
      "- **C3, iSEM's variance is below PoEM's**: Brown-Forsythe: Welch t on the absolute deviations from each\n"
      "  group's median, PoEM minus iSEM; supported when t > t_0.95(df).\n" +
      std::string(config.learners.empty()
                      ? ""
                      : "- **C4, a learner beyond PoEM and iSEM beats PoEM**: paired t over repetitions of\n"
                        "  d = V(learner) - V(PoEM) at the same K and |Q| (|Q| = 1 for learners without nodes);\n"
                        "  supported when t > t_0.95(n - 1). The gap to each problem's optimum is in report.md.\n") +
      "\n";
  int c1_yes = 0, c1_all = 0, c2_yes = 0, c2_all = 0, c3_yes = 0, c3_all = 0, c4_yes = 0, c4_all = 0;
  const SweepAlgorithm poem_algorithm{&registered("poem"), 1};
  auto values = [&](const std::string& pn, int Q, int K, const SweepAlgorithm& a) {
    return column(cells[key_of(pn, Q, K, a)], &Record::exact_infinite);
  };
  std::vector<int> Ms = config.M;
  std::sort(Ms.begin(), Ms.end());
  for (std::size_t pi = 0; pi < config.problems.size(); ++pi)
    for (int K : config.K)
      for (int Q : config.Q) {
        const std::string& pn = config.problems[pi].name;
        claims += "## " + pn + ", K = " + std::to_string(K) + ", |Q| = " + std::to_string(Q) + "\n\n";
        claims += "| M | mean | sd | C1: mean d | C1: t (crit) | C1 | C3: t (crit) | C3 |\n|---|---|---|---|---|---|---|---|\n";
        const auto poem = values(pn, Q, K, poem_algorithm);
        std::vector<double> sds;
        for (int M : Ms) {
          const auto v = values(pn, Q, K, {&registered(M == 1 ? "poem" : "isem"), M});
          const auto s = summarize(v);
          sds.push_back(s.sd);
          claims += "| " + std::to_string(M) + " | " + fmt(s.mean) + " | " + fmt(s.sd) + " | ";
          if (M == 1) {
            claims += "- | - | - | - | - |\n";
            continue;
          }
          const PairedClaim c1 = beats(v, poem);
          c1_yes += c1.supported;
          ++c1_all;
          std::vector<double> ap, ai;
          const double mp = experiments::median(poem), mi = experiments::median(v);
          for (double x : poem) ap.push_back(std::abs(x - mp));
          for (double x : v) ai.push_back(std::abs(x - mi));
          const auto [t3, df3] = welch(ap, ai);
          const double c3 = experiments::t_critical_95(df3);
          const bool ok3 = t3 > c3;
          c3_yes += ok3;
          ++c3_all;
          claims += c1.cells() + " | " + fmt(t3, 2) + " (" + fmt(c3, 2) + ") | " + (ok3 ? "supported" : "not supported") + " |\n";
        }
        bool monotone = true;
        for (std::size_t i = 1; i < sds.size(); ++i) monotone = monotone && sds[i] <= sds[i - 1] + 1e-12;
        c2_yes += monotone;
        ++c2_all;
        claims += "\nC2 (sd non-increasing in M): " + std::string(monotone ? "supported" : "not supported") + "\n\n";
        const auto all = sorted_algorithms(config, Q);
        if (std::none_of(all.begin(), all.end(), [](const SweepAlgorithm& a) { return a.slots == 0; })) continue;
        claims += "| learner | mean | sd | C4: mean d | C4: t (crit) | C4 |\n|---|---|---|---|---|---|\n";
        for (const SweepAlgorithm& a : all) {
          if (a.slots != 0) continue;
          const auto v = values(pn, Q, K, a);
          const auto s = summarize(v);
          const PairedClaim c4 = beats(v, poem);
          c4_yes += c4.supported;
          ++c4_all;
          claims += "| " + cell_label(a, cells[key_of(pn, Q, K, a)]) + " | " + fmt(s.mean) + " | " + fmt(s.sd) + " | " +
                    c4.cells() + " |\n";
        }
        claims += "\n";
      }
  claims += "## Tally\n\n- C1: " + std::to_string(c1_yes) + " of " + std::to_string(c1_all) + " comparisons supported\n" +
            "- C2: " + std::to_string(c2_yes) + " of " + std::to_string(c2_all) + " cells supported\n" + "- C3: " +
            std::to_string(c3_yes) + " of " + std::to_string(c3_all) + " comparisons supported\n";
  if (c4_all > 0)
    claims += "- C4: " + std::to_string(c4_yes) + " of " + std::to_string(c4_all) + " comparisons supported\n";
  return claims;
}

// report.md: one table per problem with its references, then the estimator table.
std::string report_text(const SweepConfig& config, std::map<CellKey, std::vector<const Record*>>& cells,
                        const std::string& estimators_md, double total_seconds, std::size_t threads) {
  std::string report = "# " + config.name + ": standard Dec-POMDP benchmarks\n\n" + config.description + "\n\n";
  report += "Exact values are infinite-horizon discounted values of the learned controllers (V_inf) and their values\n"
            "over the data horizon H (V_H); the off-policy estimate (eq. 1, rescaled to per-step time) is on a held-out\n"
            "test set of " + std::to_string(config.test_episodes) + " uniform-random episodes and estimates V_H. " +
            std::to_string(config.repetitions) + " repetitions per cell; mean +- sd over repetitions.\n\n";
  for (std::size_t pi = 0; pi < config.problems.size(); ++pi) {
    const auto& p = config.problems[pi];
    report += "## " + p.name + " (`" + p.file + "`, discount " + fmt(p.discount, 2) + ", H = " + std::to_string(p.horizon) +
              ")\n\n| K | \\|Q\\| | algorithm | V_inf | V_H | off-policy | bias (off - V_H) | ESS |\n|---|---|---|---|---|---|---|---|\n";
    for (int K : config.K)
      for (int Q : config.Q)
        for (const SweepAlgorithm& a : sorted_algorithms(config, Q)) {
          const auto& rs = cells[key_of(p.name, Q, K, a)];
          const auto [ex, eh, off, b, ess] = summarize_cell(rs);
          report += "| " + std::to_string(K) + " | " + std::to_string(Q) + " | " + cell_label(a, rs) + " | " +
                    fmt(ex.mean) + " +- " +
                    fmt(ex.sd) + " | " + fmt(eh.mean) + " +- " + fmt(eh.sd) + " | " + fmt(off.mean) + " +- " +
                    fmt(off.sd) + " | " + fmt(b.mean) + " +- " + fmt(b.sd) + " | " + fmt(ess.mean, 1) + " |\n";
        }
    report += references_report(p, config, cells);
    report += "\n";
  }
  report += "## Off-policy estimators against the exact value V_H (all learned controllers)\n\n" + estimators_md + "\n";
  report += "Claims: `claims.md`. Wall time " + fmt(total_seconds, 1) + " s on " + std::to_string(threads) + " thread(s).\n";
  return report;
}

}  // namespace

namespace {

// A record of records.jsonl (to_json's fields) back into a Record; `at` names the file and line.
Record record_from_json(const nlohmann::json& j, const std::string& file, std::size_t line) {
  try {
    Record r;
    r.problem = j.at("problem").get<std::string>();
    r.algorithm = j.at("algorithm").get<std::string>();
    if (registry_index(r.algorithm) < 0) throw std::invalid_argument("unknown algorithm \"" + r.algorithm + "\"");
    if (j.contains("simulated_episodes")) r.simulated_episodes = j.at("simulated_episodes").get<std::uint64_t>();
    r.Q = j.at("Q").get<int>();
    r.K = j.at("K").get<int>();
    r.M = j.at("M").get<int>();
    r.repetition = j.at("repetition").get<int>();
    r.exact_infinite = j.at("exact_infinite").get<double>();
    r.exact_horizon = j.at("exact_horizon").get<double>();
    r.offpolicy_test = j.at("offpolicy_test").get<double>();
    r.test_ess = j.at("test_ess").get<double>();
    r.eval_value = j.at("eval_value").get<double>();
    for (const auto& [name, v] : j.at("estimates").items())
      r.estimates[name] = v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    r.at_references = j.at("reference_values").get<std::vector<double>>();
    r.isem_iterations = j.at("isem_iterations").get<int>();
    r.poem_iterations = j.at("poem_iterations").get<int>();
    r.seconds = j.at("seconds").get<double>();
    return r;
  } catch (const std::exception& e) {
    throw engine::InputError(file, "", std::string("expected a dpomdp-sweep record (") + e.what() + ")", line);
  }
}

}  // namespace

void rewrite_reports(const SweepConfig& config) {
  namespace fs = std::filesystem;
  const fs::path dir = config.output_dir;
  const std::string config_file = (dir / "config.json").string(), records_file = (dir / "records.jsonl").string(),
                    report_file = (dir / "report.md").string();
  nlohmann::json stored;
  try {
    stored = nlohmann::json::parse(engine::read_text_file(config_file));
  } catch (const nlohmann::json::exception& e) {
    throw engine::InputError(config_file, "", std::string("expected the sweep's config (") + e.what() + ")");
  }
  if (stored != config.raw) throw engine::InputError(config_file, "", "the folder's config differs from the one given");
  std::vector<Record> records;
  {
    std::istringstream in(engine::read_text_file(records_file));
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const nlohmann::json::exception& e) {
        throw engine::InputError(records_file, "", std::string("expected a JSON record (") + e.what() + ")", n);
      }
      records.push_back(record_from_json(j, records_file, n));
    }
  }
  // Exactly the config's cells, in the order run_sweep writes them.
  std::size_t i = 0;
  for (const auto& p : config.problems)
    for (int rep = 0; rep < config.repetitions; ++rep)
      for (int K : config.K)
        for (int Q : config.Q)
          for (const SweepAlgorithm& a : cell_algorithms(config, Q)) {
            if (i >= records.size())
              throw engine::InputError(records_file, "", std::to_string(records.size()) +
                                                             " records, the config has more cells (the sweep is not finished)");
            const Record& r = records[i++];
            if (r.problem != p.name || r.repetition != rep || r.K != K || r.Q != Q || r.algorithm != a.name() ||
                r.M != a.slots)
              throw engine::InputError(records_file, "",
                                       "expected the cell " + p.name + " repetition " + std::to_string(rep) + " K " +
                                           std::to_string(K) + " Q " + std::to_string(Q) + " " + a.name() + " M " +
                                           std::to_string(a.slots),
                                       i);
          }
  if (i != records.size())
    throw engine::InputError(records_file, "", std::to_string(records.size()) + " records for " + std::to_string(i) +
                                                   " cells of the config");
  // The wall time of the run that computed the records, from its report.
  const std::string old_report = engine::read_text_file(report_file);
  const std::string mark = "Wall time ";
  const auto w = old_report.rfind(mark);
  double seconds = 0.0;
  unsigned threads = 0;
  if (w == std::string::npos ||
      std::sscanf(old_report.c_str() + w + mark.size(), "%lf s on %u thread", &seconds, &threads) != 2)
    throw engine::InputError(report_file, "", "expected its line 'Wall time X s on N thread(s).'");
  auto cells = cells_of(records);
  write_summary(dir, cells);
  const auto [estimators_md, estimators_csv] = estimator_tables(records);
  engine::write_file_atomically(dir / "estimators.csv", estimators_csv);
  engine::write_file_atomically(dir / "claims.md", claims_text(config, cells));
  engine::write_file_atomically(dir / "report.md", report_text(config, cells, estimators_md, seconds, threads));
}

void run_sweep(const SweepConfig& config, engine::ThreadPool& pool, std::ostream& progress) {
  namespace fs = std::filesystem;
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  std::vector<Record> records;
  std::string jsonl;
  std::vector<models::dpomdp::Model> models;
  for (const auto& p : config.problems) models.push_back(models::dpomdp::load_dpomdp(p.path));
  for (std::size_t pi = 0; pi < config.problems.size(); ++pi)
    for (int rep = 0; rep < config.repetitions; ++rep) {
      const RepetitionData data = collect_repetition(config, pi, models[pi], rep, pool);
      for (int K : config.K)
        for (int Q : config.Q)
          for (const SweepAlgorithm& a : cell_algorithms(config, Q)) {
            const Record r = learn_cell(config, pi, models[pi], rep, K, Q, a, data, pool);
            jsonl += record_json(r).dump() + "\n";
            records.push_back(r);
            progress << "dpomdp-sweep: " << r.problem << " rep " << rep << " K " << K << " Q " << Q << " "
                     << a.label() << ": exact " << fmt(r.exact_infinite) << ", off-policy " << fmt(r.offpolicy_test) << " ("
                     << fmt(r.seconds, 2) << " s)\n";
          }
    }

  const fs::path dir = config.output_dir;
  engine::write_file_atomically(dir / "config.json", config.raw.dump(2) + "\n");
  engine::write_file_atomically(dir / "records.jsonl", jsonl);
  auto cells = cells_of(records);
  write_summary(dir, cells);
  const auto [estimators_md, estimators_csv] = estimator_tables(records);
  engine::write_file_atomically(dir / "estimators.csv", estimators_csv);
  engine::write_file_atomically(dir / "claims.md", claims_text(config, cells));
  const double total = std::chrono::duration<double>(Clock::now() - started).count();
  engine::write_file_atomically(dir / "report.md", report_text(config, cells, estimators_md, total, pool.size()));
}

}  // namespace experiments::dpomdp
