// `macdec evaluate`: the off-policy value (the paper's eq. 1) of a controller file on a dataset,
// with the effective sample sizes of the importance weights, and (with --scenario) its
// on-policy value: the controllers run decentralized in the simulator. Prints one JSON object.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/io/output_path.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "experiments/cli/scenario_path.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/controller_policy.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sweep/records.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/estimators.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"
#include "learning/valid_sets.hpp"

namespace experiments::cli {

bool has_problem_option(const std::vector<std::string>& args);  // experiments/dpomdp/dpomdp_commands.cpp
int run_dpomdp_evaluate(const std::vector<std::string>& args);

namespace {

struct OffPolicyRequest {
  std::vector<learning::Estimator> estimators;
  std::size_t bootstrap = 0;  // resamples; 0: no interval
  std::uint64_t bootstrap_seed = 1;
  bool raw = false;  // evaluate the stored controller, not the executed (projected) one
};

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json estimate_json(const learning::EstimatorValue& v) {
  nlohmann::json j{{"defined", v.defined},
                   {"value", v.defined ? number(v.value) : nlohmann::json(nullptr)},
                   {"log_abs_value", number(v.log_abs_value)},
                   {"sign", v.sign},
                   {"ess", v.effective_sample_size},
                   {"largest_episode_share", v.largest_episode_share}};
  if (!v.defined) j["reason"] = v.reason;
  if (v.estimator == learning::Estimator::clipped && std::isfinite(v.log_clip_level)) j["log_clip_level"] = v.log_clip_level;
  return j;
}

nlohmann::json off_policy(const learning::JointController& controller, const std::string& controller_file,
                          const std::string& data_file, const std::optional<std::string>& hash, long long episodes,
                          const OffPolicyRequest& request) {
  learning::Dataset data = learning::load_dataset(data_file, hash);
  if (episodes >= 0) {
    if (static_cast<std::size_t>(episodes) > data.episodes.size())
      throw UsageError("--episodes " + std::to_string(episodes) + " exceeds the " +
                       std::to_string(data.episodes.size()) + " episodes of " + data_file);
    data = learning::slice(data, 0, static_cast<std::size_t>(episodes));
  }
  if (!controller.scenario_hash.empty() && controller.scenario_hash != data.header.scenario_hash)
    throw std::runtime_error(controller_file + " was learned on scenario " + controller.scenario_hash + " but " +
                             data_file + " comes from scenario " + data.header.scenario_hash);
  const learning::LearningData prepared = learning::prepare(data);
  learning::OffPolicyValue v;
  nlohmann::json estimates = nlohmann::json::object();
  try {
    // The policy that runs: macro-actions outside the initiation sets masked (valid_sets.hpp).
    const learning::JointController executed = request.raw ? controller : learning::executed_controller(controller, prepared);
    v = learning::evaluate_off_policy(prepared, executed);
    learning::BootstrapOptions bootstrap;
    bootstrap.resamples = std::max<std::size_t>(1, request.bootstrap);
    bootstrap.seed = request.bootstrap_seed;
    for (const auto& e : learning::estimate_with_bootstrap(prepared, executed, request.estimators, {}, bootstrap)) {
      nlohmann::json j = estimate_json(e.point);
      if (request.bootstrap > 0)
        j["interval"] = {{"defined", e.interval.defined}, {"lower", number(e.interval.lower)},
                         {"upper", number(e.interval.upper)}, {"level", e.interval.level},
                         {"resamples", e.interval.resamples}, {"undefined_resamples", e.interval.undefined_resamples}};
      estimates[std::string(learning::estimator_name(e.point.estimator))] = std::move(j);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(controller_file + " does not fit " + data_file + ": " + e.what());
  }
  return {{"data", data_file},
          {"episodes", v.episodes},
          {"policy", request.raw ? "raw controller" : "executed (projected onto the initiation sets)"},
          {"initiation_sets", prepared.has_valid_sets()},
          {"value", v.value},
          {"log_abs_value", v.log_abs_value},
          {"sign", v.sign},
          {"ess", v.effective_sample_size},
          {"contribution_ess", v.contribution_ess},
          {"estimators", std::move(estimates)}};
}

}  // namespace

int run_evaluate(const std::vector<std::string>& args) {
  if (has_problem_option(args)) return run_dpomdp_evaluate(args);  // a Dec-POMDP problem file
  namespace po = boost::program_options;
  po::options_description options("evaluate options");
  options.add_options()
      ("controller", po::value<std::string>()->required(), "controller file (JSON, from macdec learn)")
      ("data", po::value<std::string>(), "test dataset (JSON Lines), never used for training")
      ("scenario", po::value<std::string>(), "also run the controllers in this scenario (on-policy)")
      ("onpolicy-episodes", po::value<std::size_t>()->default_value(1000), "on-policy episodes")
      ("seed", po::value<std::uint64_t>()->default_value(1), "master seed of the on-policy episodes")
      ("threads", po::value<unsigned>()->default_value(engine::ThreadPool::hardware_threads()), "threads")
      ("episodes", po::value<long long>()->default_value(-1), "use only the first N episodes")
      ("hash", po::value<std::string>(), "expected scenario hash of the dataset")
      ("estimators", po::value<std::string>()->default_value("eq1,wis,wpdis,clipped"),
       "off-policy estimators to report, comma-separated: eq1, wis, wpdis, clipped")
      ("bootstrap", po::value<std::size_t>()->default_value(0), "bootstrap resamples for 90% intervals (0: none)")
      ("bootstrap-seed", po::value<std::uint64_t>()->default_value(1), "seed of the bootstrap resamples")
      ("raw", po::bool_switch(), "evaluate the stored controller as it is, not projected onto the initiation sets")
      ("out", po::value<std::string>(), "also write the result to this file");
  po::variables_map vm;
  if (!parse_options("evaluate", "--controller FILE (--data FILE | --scenario FILE) [options]", args, options, vm))
    return 0;
  if (!vm.count("data") && !vm.count("scenario")) throw UsageError("give --data (off-policy), --scenario (on-policy) or both");
  checked_threads(vm);
  checked_count(vm, "onpolicy-episodes", 1, 100'000'000);
  {
    std::vector<engine::NamedPath> inputs{{"--controller", vm["controller"].as<std::string>()}};
    if (vm.count("data")) inputs.push_back({"--data", vm["data"].as<std::string>()});
    if (vm.count("scenario")) inputs.push_back({"--scenario", vm["scenario"].as<std::string>()});
    if (vm.count("out")) engine::check_outputs({{"--out", vm["out"].as<std::string>()}}, inputs);
  }
  const std::string controller_file = vm["controller"].as<std::string>();
  const std::optional<std::string> hash =
      vm.count("hash") ? std::optional<std::string>(vm["hash"].as<std::string>()) : std::nullopt;

  const auto controller = std::make_shared<const learning::JointController>(learning::load_controller(controller_file));
  nlohmann::json out = {{"controller", controller_file}};
  OffPolicyRequest request;
  try {
    request.estimators = learning::parse_estimators(vm["estimators"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--estimators: ") + e.what());
  }
  request.bootstrap = vm["bootstrap"].as<std::size_t>();
  if (request.bootstrap > 100'000) throw UsageError("--bootstrap must be at most 100000");
  request.bootstrap_seed = vm["bootstrap-seed"].as<std::uint64_t>();
  request.raw = vm["raw"].as<bool>();
  if (vm.count("data"))
    out["off_policy"] = off_policy(*controller, controller_file, vm["data"].as<std::string>(), hash,
                                   vm["episodes"].as<long long>(), request);
  if (vm.count("scenario")) {
    const std::string scenario_file = resolve_scenario_path(vm["scenario"].as<std::string>());
    const models::Scenario scenario = models::load_scenario(scenario_file);
    const std::string scenario_id = scenario_hash(scenario_file);
    if (!controller->scenario_hash.empty() && controller->scenario_hash != scenario_id)
      throw std::runtime_error(controller_file + " was learned on scenario " + controller->scenario_hash + " but " +
                               scenario_file + " is scenario " + scenario_id);
    engine::ThreadPool pool(vm["threads"].as<unsigned>());
    const auto r = evaluate_on_policy(scenario, controller_policy_factory(controller), vm["seed"].as<std::uint64_t>(),
                                      vm["onpolicy-episodes"].as<std::size_t>(), pool);
    out["on_policy"] = {{"scenario", scenario_file},
                        {"seed", vm["seed"].as<std::uint64_t>()},
                        {"discounted_return", to_json(r.discounted_return)},
                        {"victims_saved", to_json(r.saved)},
                        {"victims_lost", to_json(r.lost)}};
  }
  std::cout << out.dump() << "\n";
  if (vm.count("out")) write_file_atomically(vm["out"].as<std::string>(), out.dump(2) + "\n");
  return 0;
}

}  // namespace experiments::cli

