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
#include "experiments/dpomdp/dpomdp_experiments.hpp"
#include "experiments/scenario_files.hpp"
#include "engine/json_input.hpp"
#include "experiments/statistics.hpp"
#include "learning/isem.hpp"
#include "learning/learning_data.hpp"
#include "learning/estimators.hpp"
#include "learning/off_policy.hpp"

namespace experiments::dpomdp {

SweepConfig load_sweep_config(const std::string& file) {
  SweepConfig c;
  c.raw = engine::read_json_file(file);
  const engine::JsonSource source{file};
  const engine::JsonObject root(c.raw, source);
  root.only({"name", "description", "output_dir", "problems", "Q", "K", "M", "repetitions", "seed", "evaluation",
             "poem", "isem"});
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
  if (root.has("poem")) {
    const auto p = root.object("poem");
    p.only({"tolerance", "max_iterations"});
    c.poem.tolerance = p.number_or("tolerance", 1e-6, 0.0, 1.0);
    c.poem.max_iterations = static_cast<int>(p.integer_or("max_iterations", 300, 1, 1000000));
  }
  if (root.has("isem")) {
    const auto p = root.object("isem");
    p.only({"epsilon", "t_max"});
    c.epsilon = p.number_or("epsilon", 0.05, 0.0, 1e12);
    c.t_max = static_cast<int>(p.integer_or("t_max", 10, 1, 100000));
  }
  return c;
}

namespace {

struct Record {
  std::string problem;
  int Q = 0, K = 0, M = 0, repetition = 0;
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
          {"algorithm", r.M == 1 ? "poem" : "isem"},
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

using CellKey = std::tuple<std::string, int, int, int>;  // problem, Q, K, M

// One table per reference value of the problem: the learned controllers' exact values at the
// reference's horizon and discount beside it. For an optimum over all policies, a learned
// controller above it would be an error of the evaluation or of the problem file: counted.
std::string references_report(const SweepProblem& p, const SweepConfig& config, const std::vector<int>& Ms,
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
        for (int M : Ms) {
          const auto it = cells.find({p.name, Q, K, M});
          if (it == cells.end()) continue;
          std::vector<double> v;
          for (const auto* r : it->second) v.push_back(r->at_references[i]);
          const auto s = summarize(v);
          const double best = *std::max_element(v.begin(), v.end());
          for (double x : v) above += x > ref.value + 1e-6 * std::max(1.0, std::abs(ref.value));
          controllers += static_cast<int>(v.size());
          out += "| " + std::to_string(K) + " | " + std::to_string(Q) + " | " +
                 (M == 1 ? std::string("PoEM") : "iSEM M=" + std::to_string(M)) + " | " + fmt(s.mean) + " +- " +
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

// Learns one cell's controller (M = 1 is PoEM) and evaluates it exactly and off-policy.
Record learn_cell(const SweepConfig& config, std::size_t pi, const models::dpomdp::Model& model, int rep, int K, int Q,
                  int M, const RepetitionData& data, engine::ThreadPool& pool) {
  using Clock = std::chrono::steady_clock;
  const auto& problem = config.problems[pi];
  const learning::LearningData& train = data.train.at(K);
  const learning::LearningData& eval = data.eval.at(K);
  const learning::LearningData& test = data.test;
  const auto t0 = Clock::now();
  learning::IsemConfig ic;
  ic.slots = M;
  ic.epsilon = config.epsilon;
  ic.max_iterations = config.t_max;
  ic.poem = config.poem;
  // The same seed for every M: slot i's start at iteration t is the same in all of them.
  ic.seed = engine::derive_seed(config.seed, std::vector<std::uint64_t>{pi, static_cast<std::uint64_t>(rep), 3,
                                                                       static_cast<std::uint64_t>(K),
                                                                       static_cast<std::uint64_t>(Q)});
  const std::vector<int> nodes{Q};
  auto result = learning::run_isem(train, eval, nodes, ic, pool);
  result.best.scenario_hash = model.hash;
  Record r;
  r.problem = problem.name;
  r.Q = Q;
  r.K = K;
  r.M = M;
  r.repetition = rep;
  r.exact_infinite = exact_value(model, result.best, problem.discount, 0).value;
  r.exact_horizon = exact_value(model, result.best, problem.discount, problem.horizon).value;
  for (const auto& ref : problem.references)
    r.at_references.push_back(exact_value(model, result.best, ref.discount, ref.horizon).value);
  const auto v = learning::evaluate_off_policy(test, result.best);
  r.offpolicy_test = v.value / problem.discount;  // rewards at t + 1: rescale to per-step time
  r.test_ess = v.effective_sample_size;
  for (const auto& e : learning::estimate(test, result.best, learning::all_estimators()))
    r.estimates[std::string(learning::estimator_name(e.estimator))] =
        e.defined ? e.value / problem.discount : std::nan("");
  r.eval_value = result.best_value.value / problem.discount;
  r.isem_iterations = static_cast<int>(result.iterations.size());
  for (const auto& it : result.iterations)
    for (const auto& run : it.runs) r.poem_iterations += run.poem.iterations;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

// summary.csv and summary.json: mean, sd, se and n per cell.
void write_summary(const std::filesystem::path& dir, const std::map<CellKey, std::vector<const Record*>>& cells) {
  std::string csv =
      "problem,Q,K,M,algorithm,n,exact_mean,exact_sd,exact_se,exact_horizon_mean,exact_horizon_sd,offpolicy_mean,"
      "offpolicy_sd,bias_mean,bias_sd,test_ess_mean\n";
  nlohmann::json summary = nlohmann::json::array();
  for (const auto& [key, rs] : cells) {
    const auto& [problem, Q, K, M] = key;
    const auto [ex, eh, off, b, ess] = summarize_cell(rs);
    std::ostringstream line;
    line.precision(10);
    line << problem << "," << Q << "," << K << "," << M << "," << (M == 1 ? "poem" : "isem") << "," << ex.n << ","
         << ex.mean << "," << ex.sd << "," << ex.se << "," << eh.mean << "," << eh.sd << "," << off.mean << "," << off.sd
         << "," << b.mean << "," << b.sd << "," << ess.mean << "\n";
    csv += line.str();
    summary.push_back({{"problem", problem}, {"Q", Q}, {"K", K}, {"M", M}, {"algorithm", M == 1 ? "poem" : "isem"},
                       {"exact_infinite", experiments::to_json(ex)}, {"exact_horizon", experiments::to_json(eh)},
                       {"offpolicy_test", experiments::to_json(off)}, {"offpolicy_bias", experiments::to_json(b)},
                       {"test_ess", experiments::to_json(ess)}});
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
      "  group's median, PoEM minus iSEM; supported when t > t_0.95(df).\n\n";
  int c1_yes = 0, c1_all = 0, c2_yes = 0, c2_all = 0, c3_yes = 0, c3_all = 0;
  std::vector<int> Ms = config.M;
  std::sort(Ms.begin(), Ms.end());
  for (std::size_t pi = 0; pi < config.problems.size(); ++pi)
    for (int K : config.K)
      for (int Q : config.Q) {
        const std::string& pn = config.problems[pi].name;
        claims += "## " + pn + ", K = " + std::to_string(K) + ", |Q| = " + std::to_string(Q) + "\n\n";
        claims += "| M | mean | sd | C1: mean d | C1: t (crit) | C1 | C3: t (crit) | C3 |\n|---|---|---|---|---|---|---|---|\n";
        const auto poem = column(cells[{pn, Q, K, 1}], &Record::exact_infinite);
        std::vector<double> sds;
        for (int M : Ms) {
          const auto v = column(cells[{pn, Q, K, M}], &Record::exact_infinite);
          const auto s = summarize(v);
          sds.push_back(s.sd);
          claims += "| " + std::to_string(M) + " | " + fmt(s.mean) + " | " + fmt(s.sd) + " | ";
          if (M == 1) {
            claims += "- | - | - | - | - |\n";
            continue;
          }
          std::vector<double> d(v.size());
          for (std::size_t i = 0; i < v.size(); ++i) d[i] = v[i] - poem[i];
          const auto sd = summarize(d);
          const double t1 = experiments::paired_t(d).t;
          const double c1 = experiments::t_critical_95(sd.n - 1);
          const bool ok1 = t1 > c1;
          c1_yes += ok1;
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
          claims += fmt(sd.mean) + " | " + fmt(t1, 2) + " (" + fmt(c1, 2) + ") | " + (ok1 ? "supported" : "not supported") +
                    " | " + fmt(t3, 2) + " (" + fmt(c3, 2) + ") | " + (ok3 ? "supported" : "not supported") + " |\n";
        }
        bool monotone = true;
        for (std::size_t i = 1; i < sds.size(); ++i) monotone = monotone && sds[i] <= sds[i - 1] + 1e-12;
        c2_yes += monotone;
        ++c2_all;
        claims += "\nC2 (sd non-increasing in M): " + std::string(monotone ? "supported" : "not supported") + "\n\n";
      }
  claims += "## Tally\n\n- C1: " + std::to_string(c1_yes) + " of " + std::to_string(c1_all) + " comparisons supported\n" +
            "- C2: " + std::to_string(c2_yes) + " of " + std::to_string(c2_all) + " cells supported\n" + "- C3: " +
            std::to_string(c3_yes) + " of " + std::to_string(c3_all) + " comparisons supported\n";
  return claims;
}

// report.md: one table per problem with its references, then the estimator table.
std::string report_text(const SweepConfig& config, std::map<CellKey, std::vector<const Record*>>& cells,
                        const std::string& estimators_md, double total_seconds, std::size_t threads) {
  std::vector<int> Ms = config.M;
  std::sort(Ms.begin(), Ms.end());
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
        for (int M : Ms) {
          const auto& rs = cells[{p.name, Q, K, M}];
          const auto [ex, eh, off, b, ess] = summarize_cell(rs);
          report += "| " + std::to_string(K) + " | " + std::to_string(Q) + " | " +
                    (M == 1 ? std::string("PoEM") : "iSEM M=" + std::to_string(M)) + " | " + fmt(ex.mean) + " +- " +
                    fmt(ex.sd) + " | " + fmt(eh.mean) + " +- " + fmt(eh.sd) + " | " + fmt(off.mean) + " +- " +
                    fmt(off.sd) + " | " + fmt(b.mean) + " +- " + fmt(b.sd) + " | " + fmt(ess.mean, 1) + " |\n";
        }
    report += references_report(p, config, Ms, cells);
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
  } catch (const nlohmann::json::exception& e) {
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
          for (int M : config.M) {
            if (i >= records.size())
              throw engine::InputError(records_file, "", std::to_string(records.size()) +
                                                             " records, the config has more cells (the sweep is not finished)");
            const Record& r = records[i++];
            if (r.problem != p.name || r.repetition != rep || r.K != K || r.Q != Q || r.M != M)
              throw engine::InputError(records_file, "",
                                       "expected the cell " + p.name + " repetition " + std::to_string(rep) + " K " +
                                           std::to_string(K) + " Q " + std::to_string(Q) + " M " + std::to_string(M),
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
  std::map<CellKey, std::vector<const Record*>> cells;
  for (const auto& r : records) cells[{r.problem, r.Q, r.K, r.M}].push_back(&r);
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
          for (int M : config.M) {
            const Record r = learn_cell(config, pi, models[pi], rep, K, Q, M, data, pool);
            jsonl += to_json(r).dump() + "\n";
            records.push_back(r);
            progress << "dpomdp-sweep: " << r.problem << " rep " << rep << " K " << K << " Q " << Q << " M " << M
                     << ": exact " << fmt(r.exact_infinite) << ", off-policy " << fmt(r.offpolicy_test) << " ("
                     << fmt(r.seconds, 2) << " s)\n";
          }
    }

  const fs::path dir = config.output_dir;
  engine::write_file_atomically(dir / "config.json", config.raw.dump(2) + "\n");
  engine::write_file_atomically(dir / "records.jsonl", jsonl);
  std::map<CellKey, std::vector<const Record*>> cells;
  for (const auto& r : records) cells[{r.problem, r.Q, r.K, r.M}].push_back(&r);
  write_summary(dir, cells);
  const auto [estimators_md, estimators_csv] = estimator_tables(records);
  engine::write_file_atomically(dir / "estimators.csv", estimators_csv);
  engine::write_file_atomically(dir / "claims.md", claims_text(config, cells));
  const double total = std::chrono::duration<double>(Clock::now() - started).count();
  engine::write_file_atomically(dir / "report.md", report_text(config, cells, estimators_md, total, pool.size()));
}

}  // namespace experiments::dpomdp
