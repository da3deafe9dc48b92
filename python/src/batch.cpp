// The batch calls: collect, evaluate, estimate and sweep (learn is in learn.cpp). Each is one call
// of the library's function behind the matching command (`macdec collect`, `evaluate`, `sweep`),
// run with the GIL released; results come back as Dataset/Controller objects or plain dicts.
#include <optional>

#include <nlohmann/json.hpp>

#include "common.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "learning/estimators.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"
#include "learning/valid_sets.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/simulator.hpp"

namespace macdec_python {

namespace {

py::dict statistic(const experiments::Statistic& s) {
  py::dict d;
  d["mean"] = s.mean;
  d["sd"] = s.sd;
  d["se"] = s.se;
  d["n"] = s.n;
  return d;
}

py::object number(double x) { return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none()); }

// The controller runs on the scenario's robots: one agent per robot, |O| and |M_n| of each.
void check_fits_scenario(const learning::JointController& c, const models::Scenario& s, const std::string& hash) {
  const models::Simulator probe(s);
  if (static_cast<int>(c.agents.size()) != probe.robot_count())
    throw py::value_error("the controller has " + std::to_string(c.agents.size()) + " agents, scenario " + s.name +
                          " has " + std::to_string(probe.robot_count()) + " robots");
  for (int r = 0; r < probe.robot_count(); ++r) {
    const auto& a = c.agents[static_cast<std::size_t>(r)];
    if (a.observations() != probe.observation_count() || a.actions() != probe.macro_action_count(r))
      throw py::value_error("agent " + std::to_string(r) + " of the controller has " + std::to_string(a.observations()) +
                            " observations and " + std::to_string(a.actions()) + " macro-actions; robot " +
                            std::to_string(r) + " of scenario " + s.name + " has " +
                            std::to_string(probe.observation_count()) + " and " +
                            std::to_string(probe.macro_action_count(r)));
  }
  if (!c.scenario_hash.empty() && c.scenario_hash != hash)
    throw py::value_error("the controller was learned on scenario " + c.scenario_hash + " but " + s.source +
                          " is scenario " + hash);
}

DatasetHandle collect_sar(const ScenarioHandle& sc, std::size_t episodes, std::uint64_t seed, const std::string& policy,
                          double rho, const std::optional<ControllerHandle>& controller, double epsilon,
                          std::size_t first_episode, unsigned threads) {
  if (episodes < 1) throw py::value_error("collect: episodes must be at least 1");
  if (!(rho >= 0.0 && rho <= 1.0)) throw py::value_error("collect: rho must be in [0, 1], got " + std::to_string(rho));
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw py::value_error("collect: epsilon must be in [0, 1], got " + std::to_string(epsilon));
  experiments::CollectionRequest request;
  request.scenario_path = sc.path;
  request.policy = policy;
  request.rho = rho;
  request.seed = seed;
  request.episodes = episodes;
  request.first_episode = first_episode;
  models::PolicyFactory factory;
  if (controller) {
    if (policy != "controller")
      throw py::value_error("collect: a controller goes with policy='controller', not '" + policy + "'");
    check_fits_scenario(*controller->controller, *sc.scenario, sc.hash);
    // With probability 1 - epsilon the controller's row, else uniform, masked to the initiation
    // set by the executor (experiments::dpomdp::mixed_controller is domain-free).
    request.rho = 1.0 - epsilon;
    factory = experiments::controller_policy_factory(std::make_shared<const learning::JointController>(
        experiments::dpomdp::mixed_controller(*controller->controller, 1.0 - epsilon)));
  } else if (policy == "controller") {
    throw py::value_error("collect: policy='controller' needs controller=");
  } else if (policy != "random" && policy != "expert" && policy != "behaviour") {
    throw py::value_error("collect: policy must be behaviour, expert, random or controller, not '" + policy + "'");
  } else if (epsilon != 0.0) {
    throw py::value_error("collect: epsilon goes with a controller (the behaviour policy's share is rho)");
  }
  experiments::require_victims(*sc.scenario);
  py::gil_scoped_release release;
  engine::ThreadPool pool(pool_size(threads));
  if (!factory) factory = models::builtin_policy_factory(request.policy, *sc.scenario, request.rho);
  return DatasetHandle{std::make_shared<const learning::Dataset>(
      experiments::collect_dataset(*sc.scenario, sc.hash, factory, request, pool))};
}

DatasetHandle collect_problem(const ProblemHandle& pr, std::size_t episodes, std::uint64_t seed, int horizon,
                              std::optional<double> discount, const std::string& policy,
                              const std::optional<ControllerHandle>& controller, double epsilon,
                              std::size_t first_episode, unsigned threads) {
  if (episodes < 1) throw py::value_error("collect: episodes must be at least 1");
  if (horizon < 1) throw py::value_error("collect: a problem needs horizon >= 1");
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw py::value_error("collect: epsilon must be in [0, 1], got " + std::to_string(epsilon));
  experiments::dpomdp::CollectOptions o;
  o.horizon = horizon;
  o.discount = discount ? *discount : pr.model->discount;
  if (!(o.discount > 0.0 && o.discount <= 1.0))
    throw py::value_error("collect: the discount must be in (0, 1], got " + std::to_string(o.discount) +
                          (discount ? "" : " (the file's discount line; pass discount=)"));
  if (controller) {
    if (policy != "controller")
      throw py::value_error("collect: a controller goes with policy='controller', not '" + policy + "'");
    o.policy = "mixed";
    o.controller = controller->controller;
    o.mix = 1.0 - epsilon;
  } else if (policy != "random") {
    throw py::value_error("collect: on a problem the policy is random or controller (with controller=), not '" + policy +
                          "'");
  }
  o.episodes = episodes;
  o.seed = seed;
  o.first_episode = first_episode;
  py::gil_scoped_release release;
  engine::ThreadPool pool(pool_size(threads));
  return DatasetHandle{std::make_shared<const learning::Dataset>(experiments::dpomdp::collect_dataset(*pr.model, o, pool))};
}

py::dict evaluate(const ControllerHandle& c, const std::optional<ScenarioHandle>& scenario,
                  const std::optional<ProblemHandle>& problem, std::optional<int> horizon, std::optional<double> discount,
                  std::size_t episodes, std::uint64_t seed, unsigned threads) {
  if (scenario.has_value() == problem.has_value()) throw py::value_error("evaluate: give exactly one of scenario= and problem=");
  if (episodes < 1) throw py::value_error("evaluate: episodes must be at least 1");
  py::dict out;
  if (scenario) {
    check_fits_scenario(*c.controller, *scenario->scenario, scenario->hash);
    experiments::OnPolicyResult r;
    {
      py::gil_scoped_release release;
      engine::ThreadPool pool(pool_size(threads));
      r = experiments::evaluate_on_policy(*scenario->scenario, experiments::controller_policy_factory(c.controller), seed,
                                          episodes, pool);
    }
    out["scenario"] = scenario->path;
    out["seed"] = seed;
    out["episodes"] = episodes;
    out["discounted_return"] = statistic(r.discounted_return);
    out["victims_saved"] = statistic(r.saved);
    out["victims_lost"] = statistic(r.lost);
    return out;
  }
  const auto& model = *problem->model;
  if (!horizon) throw py::value_error("evaluate: a problem needs horizon= (0 = infinite, with a discount < 1)");
  if (*horizon < 0) throw py::value_error("evaluate: horizon must be >= 0 (0 = infinite)");
  const double g = discount ? *discount : model.discount;
  if (!(g > 0.0 && g <= 1.0)) throw py::value_error("evaluate: the discount must be in (0, 1], got " + std::to_string(g));
  if (*horizon == 0 && g >= 1.0) throw py::value_error("evaluate: horizon 0 (infinite) needs a discount < 1");
  experiments::dpomdp::check_controller_fits(model, *c.controller);
  if (!c.controller->scenario_hash.empty() && c.controller->scenario_hash != model.hash)
    throw py::value_error("the controller was learned on problem " + c.controller->scenario_hash + " but " +
                          problem->path + " is problem " + model.hash);
  experiments::dpomdp::ExactValue exact;
  experiments::Statistic s;
  int h = *horizon;
  {
    py::gil_scoped_release release;
    exact = experiments::dpomdp::exact_value(model, *c.controller, g, *horizon);
    if (h == 0) h = experiments::dpomdp::truncation_horizon(model, g);
    engine::ThreadPool pool(pool_size(threads));
    s = experiments::dpomdp::on_policy_value(model, *c.controller, g, h, episodes, seed, pool);
  }
  py::dict ex;
  ex["value"] = exact.value;
  ex["horizon"] = *horizon;
  ex["discount"] = g;
  out["problem"] = problem->path;
  out["exact"] = ex;
  py::dict op = statistic(s);
  op["episodes"] = episodes;
  op["horizon"] = h;
  op["truncated"] = *horizon == 0;
  op["seed"] = seed;
  out["on_policy"] = op;
  return out;
}

py::dict estimate(const ControllerHandle& c, const DatasetHandle& d, const std::vector<std::string>& names, bool raw,
                  std::size_t bootstrap, std::uint64_t bootstrap_seed) {
  std::vector<learning::Estimator> estimators;
  for (const auto& n : names) estimators.push_back(learning::parse_estimator(n));
  if (estimators.empty()) throw py::value_error("estimate: no estimators");
  if (bootstrap > 100'000) throw py::value_error("estimate: bootstrap must be at most 100000");
  const learning::Dataset& data = *d.data;
  if (!c.controller->scenario_hash.empty() && c.controller->scenario_hash != data.header.scenario_hash)
    throw py::value_error("the controller was learned on scenario " + c.controller->scenario_hash +
                          " but the dataset comes from scenario " + data.header.scenario_hash);
  learning::OffPolicyValue v;
  std::vector<learning::EstimateWithInterval> values;
  bool has_sets = false;
  {
    py::gil_scoped_release release;
    const learning::LearningData prepared = learning::prepare(data);
    has_sets = prepared.has_valid_sets();
    // The executed policy, as `macdec evaluate --data` evaluates it (--raw: the stored one).
    const learning::JointController executed = raw ? *c.controller : learning::executed_controller(*c.controller, prepared);
    v = learning::evaluate_off_policy(prepared, executed);
    learning::BootstrapOptions b;
    b.resamples = std::max<std::size_t>(1, bootstrap);
    b.seed = bootstrap_seed;
    values = learning::estimate_with_bootstrap(prepared, executed, estimators, {}, b);
  }
  py::dict out;
  out["episodes"] = v.episodes;
  out["policy"] = raw ? "raw controller" : "executed (projected onto the initiation sets)";
  out["initiation_sets"] = has_sets;
  out["value"] = v.value;
  out["log_abs_value"] = v.log_abs_value;
  out["sign"] = v.sign;
  out["ess"] = v.effective_sample_size;
  out["contribution_ess"] = v.contribution_ess;
  py::dict by_name;
  for (const auto& e : values) {
    py::dict j;
    j["defined"] = e.point.defined;
    j["value"] = e.point.defined ? number(e.point.value) : py::object(py::none());
    j["log_abs_value"] = number(e.point.log_abs_value);
    j["sign"] = e.point.sign;
    j["ess"] = e.point.effective_sample_size;
    j["largest_episode_share"] = e.point.largest_episode_share;
    if (!e.point.defined) j["reason"] = e.point.reason;
    if (bootstrap > 0) {
      py::dict i;
      i["defined"] = e.interval.defined;
      i["lower"] = number(e.interval.lower);
      i["upper"] = number(e.interval.upper);
      i["level"] = e.interval.level;
      i["resamples"] = e.interval.resamples;
      i["undefined_resamples"] = e.interval.undefined_resamples;
      j["interval"] = i;
    }
    by_name[py::str(std::string(learning::estimator_name(e.point.estimator)))] = j;
  }
  out["estimators"] = by_name;
  return out;
}

py::dict sweep(const std::string& config_file, const std::optional<std::string>& output_dir, unsigned threads,
               bool figures, std::size_t stop_after) {
  experiments::SweepOutcome outcome;
  std::string dir;
  {
    py::gil_scoped_release release;
    experiments::SweepConfig config = experiments::load_sweep_config(config_file);
    if (output_dir) {
      config.output_dir = *output_dir;
      config.source["output_dir"] = config.output_dir;  // the stored config says where it ran (as the CLI)
    }
    experiments::SweepOptions options;
    options.threads = pool_size(threads);
    options.figures = figures;
    options.stop_after = stop_after;
    outcome = experiments::run_sweep(config, options);
    dir = config.output_dir;
  }
  py::dict out;
  out["output_dir"] = dir;
  out["total"] = outcome.total;
  out["already_done"] = outcome.already_done;
  out["run"] = outcome.run;
  out["complete"] = outcome.complete;
  return out;
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def(
      "collect",
      [](const py::object& source, std::size_t episodes, std::uint64_t seed, const std::string& policy, double rho,
         const std::optional<ControllerHandle>& controller, double epsilon, std::optional<int> horizon,
         std::optional<double> discount, std::size_t first_episode, unsigned threads) {
        if (py::isinstance<ScenarioHandle>(source)) {
          if (horizon || discount) throw py::value_error("collect: horizon= and discount= apply to problems only");
          return collect_sar(source.cast<const ScenarioHandle&>(), episodes, seed, policy, rho, controller, epsilon,
                             first_episode, threads);
        }
        if (py::isinstance<ProblemHandle>(source)) {
          if (!horizon) throw py::value_error("collect: a problem needs horizon=");
          return collect_problem(source.cast<const ProblemHandle&>(), episodes, seed, *horizon, discount,
                                 policy == "behaviour" ? std::string("random") : policy, controller, epsilon,
                                 first_episode, threads);
        }
        throw py::value_error("collect: the source must be a macdec.Scenario or a macdec.Problem");
      },
      py::arg("source"), py::arg("episodes"), py::arg("seed") = 1, py::arg("policy") = "behaviour", py::arg("rho") = 0.85,
      py::arg("controller") = py::none(), py::arg("epsilon") = 0.0, py::arg("horizon") = py::none(),
      py::arg("discount") = py::none(), py::arg("first_episode") = 0, py::arg("threads") = 0,
      "Records episodes as a Dataset (the file `macdec collect` writes, byte for byte, whatever threads).");
  m.def("evaluate", &evaluate, py::arg("controller"), py::kw_only(), py::arg("scenario") = py::none(),
        py::arg("problem") = py::none(), py::arg("horizon") = py::none(), py::arg("discount") = py::none(),
        py::arg("episodes") = 1000, py::arg("seed") = 1, py::arg("threads") = 0,
        "On-policy value of a controller in a scenario (or exact and Monte Carlo values on a problem).");
  m.def("estimate", &estimate, py::arg("controller"), py::arg("dataset"),
        py::arg("estimators") = std::vector<std::string>{"eq1", "wis", "wpdis", "clipped"}, py::arg("raw") = false,
        py::arg("bootstrap") = 0, py::arg("bootstrap_seed") = 1,
        "Off-policy estimates of a controller on a dataset (as `macdec evaluate --data`).");
  m.def("sweep", &sweep, py::arg("config"), py::arg("output_dir") = py::none(), py::arg("threads") = 0,
        py::arg("figures") = true, py::arg("stop_after") = 0, "Runs the experiment runner on a sweep config.");
}

}  // namespace macdec_python
