// `macdec collect --problem`, `macdec evaluate --problem` and `macdec dpomdp-sweep`: the standard
// Dec-POMDP benchmarks (docs/dpomdp.md). `collect` and `evaluate` hand over to these functions
// when their arguments contain --problem.
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/io/atomic_file.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "experiments/dpomdp/dpomdp_sweep.hpp"
#include "experiments/progress.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/dpomdp/optimal_value.hpp"

namespace experiments::cli {

namespace po = boost::program_options;

bool has_problem_option(const std::vector<std::string>& args) {
  for (const auto& a : args)
    if (a == "--problem" || a.rfind("--problem=", 0) == 0) return true;
  return false;
}

namespace {

double discount_of(const po::variables_map& vm, const models::dpomdp::Model& model) {
  const double g = vm.count("discount") ? vm["discount"].as<double>() : model.discount;
  if (!(g > 0.0 && g <= 1.0))
    throw UsageError("the discount must be in (0, 1] (the file says " + std::to_string(model.discount) +
                     "; override it with --discount)");
  return g;
}

unsigned threads_of(const po::variables_map& vm) {
  const unsigned t = vm["threads"].as<unsigned>();
  if (t == 0) throw UsageError("--threads must be at least 1");
  return t;
}

}  // namespace

int run_dpomdp_collect(const std::vector<std::string>& args) {
  po::options_description options("collect options (Dec-POMDP problem)");
  options.add_options()
      ("problem", po::value<std::string>()->required(), "problem file (.dpomdp or .dpomdp.gz)")
      ("horizon", po::value<int>()->required(), "steps per episode, >= 1")
      ("discount", po::value<double>(), "discount per step (default: the file's discount line)")
      ("policy", po::value<std::string>()->default_value("random"), "random | mixed | controller (the default with --controller)")
      ("controller", po::value<std::string>(), "controller file for --policy mixed or controller")
      ("mix", po::value<double>(), "--policy mixed: probability of the controller's choice, else uniform")
      ("epsilon", po::value<double>(), "--controller: share of uniformly random actions, in [0, 1] (0)")
      ("episodes,K", po::value<std::size_t>()->required(), "number of episodes K")
      ("seed", po::value<std::uint64_t>()->default_value(1), "master seed")
      ("first-episode", po::value<std::size_t>()->default_value(0), "index of the first episode")
      ("threads", po::value<unsigned>()->default_value(1), "worker threads (the file does not depend on them)")
      ("out,o", po::value<std::string>()->required(), "dataset file to write (.jsonl)");
  po::variables_map vm;
  if (!parse_options("collect", "--problem FILE --horizon H -K N --out FILE [options]", args, options, vm)) return 0;
  const auto model = models::dpomdp::load_dpomdp(vm["problem"].as<std::string>());
  dpomdp::CollectOptions o;
  o.horizon = vm["horizon"].as<int>();
  if (o.horizon < 1) throw UsageError("--horizon must be at least 1");
  o.discount = discount_of(vm, model);
  o.policy = vm["policy"].as<std::string>();
  if (vm["policy"].defaulted() && vm.count("controller")) o.policy = "controller";
  if (vm.count("epsilon") && o.policy != "controller") throw UsageError("--epsilon goes with --controller FILE (--policy controller)");
  o.episodes = vm["episodes"].as<std::size_t>();
  if (o.episodes == 0) throw UsageError("--episodes must be at least 1");
  o.seed = vm["seed"].as<std::uint64_t>();
  o.first_episode = vm["first-episode"].as<std::size_t>();
  if (o.policy == "mixed" || o.policy == "controller") {
    if (o.policy == "mixed") {
      if (!vm.count("controller") || !vm.count("mix")) throw UsageError("--policy mixed needs --controller C and --mix E");
      o.mix = vm["mix"].as<double>();
      if (!(o.mix >= 0.0 && o.mix <= 1.0)) throw UsageError("--mix must be in [0, 1]");
    } else {
      if (!vm.count("controller")) throw UsageError("--policy controller needs --controller C");
      if (vm.count("mix")) throw UsageError("--mix goes with --policy mixed; use --epsilon with --controller");
      o.epsilon = vm.count("epsilon") ? vm["epsilon"].as<double>() : 0.0;
      if (!(o.epsilon >= 0.0 && o.epsilon <= 1.0)) throw UsageError("--epsilon must be in [0, 1]");
    }
    const std::string file = vm["controller"].as<std::string>();
    auto c = std::make_shared<learning::JointController>(learning::load_controller(file));
    try {
      dpomdp::check_controller_fits(model, *c);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file + " does not fit " + vm["problem"].as<std::string>() + ": " + e.what());
    }
    if (o.policy == "controller" && !c->scenario_hash.empty() && c->scenario_hash != model.hash)
      throw std::runtime_error(file + " was learned on problem " + c->scenario_hash + " but " +
                               vm["problem"].as<std::string>() + " is problem " + model.hash);
    o.controller = std::move(c);
  } else if (o.policy == "random") {
    if (vm.count("controller") || vm.count("mix")) throw UsageError("--controller and --mix go with --policy mixed");
  } else {
    throw UsageError("--policy must be random, mixed or controller (with a --problem)");
  }
  engine::ThreadPool pool(threads_of(vm));
  const learning::Dataset data = dpomdp::collect_dataset(model, o, pool);
  const std::string out = vm["out"].as<std::string>();
  learning::save_dataset(data, out);
  std::cout << "wrote " << out << ": " << data.episodes.size() << " episodes of " << o.horizon << " steps, problem "
            << model.name << " (" << model.hash << "), discount " << o.discount << "\n";
  return 0;
}

int run_dpomdp_evaluate(const std::vector<std::string>& args) {
  po::options_description options("evaluate options (Dec-POMDP problem)");
  options.add_options()
      ("problem", po::value<std::string>()->required(), "problem file (.dpomdp or .dpomdp.gz)")
      ("horizon", po::value<int>()->required(), "horizon of the exact value; 0 = infinite (needs discount < 1)")
      ("discount", po::value<double>(), "discount per step (default: the file's discount line)")
      ("controller", po::value<std::string>()->required(), "controller file (JSON, from macdec learn)")
      ("data", po::value<std::string>(), "test dataset for the off-policy estimate (eq. 1)")
      ("onpolicy-episodes", po::value<std::size_t>()->default_value(1000), "on-policy Monte Carlo episodes (0: none)")
      ("seed", po::value<std::uint64_t>()->default_value(1), "master seed of the on-policy episodes")
      ("threads", po::value<unsigned>()->default_value(1), "worker threads (results do not depend on them)")
      ("out", po::value<std::string>(), "also write the result to this file");
  po::variables_map vm;
  if (!parse_options("evaluate", "--problem FILE --horizon H --controller FILE [--data FILE] [options]", args, options,
                     vm))
    return 0;
  const std::string problem_file = vm["problem"].as<std::string>();
  const auto model = models::dpomdp::load_dpomdp(problem_file);
  const int horizon = vm["horizon"].as<int>();
  if (horizon < 0) throw UsageError("--horizon must be >= 0 (0 = infinite)");
  const double discount = discount_of(vm, model);
  if (horizon == 0 && discount >= 1.0) throw UsageError("--horizon 0 (infinite) needs a discount < 1 (--discount)");
  const std::string controller_file = vm["controller"].as<std::string>();
  const learning::JointController controller = learning::load_controller(controller_file);
  try {
    dpomdp::check_controller_fits(model, controller);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(controller_file + " does not fit " + problem_file + ": " + e.what());
  }
  if (!controller.scenario_hash.empty() && controller.scenario_hash != model.hash)
    throw std::runtime_error(controller_file + " was learned on problem " + controller.scenario_hash + " but " +
                             problem_file + " is problem " + model.hash);
  const auto exact = dpomdp::exact_value(model, controller, discount, horizon);
  nlohmann::json out = {{"controller", controller_file},
                        {"problem", {{"file", problem_file}, {"name", model.name}, {"hash", model.hash}}},
                        {"exact", {{"value", exact.value}, {"horizon", horizon}, {"discount", discount}}}};
  if (vm.count("data")) {
    const std::string data_file = vm["data"].as<std::string>();
    const learning::Dataset data = learning::load_dataset(data_file, model.hash);
    if (std::abs(data.header.gamma - discount) > 1e-12)
      throw std::runtime_error(data_file + " was collected with discount " + std::to_string(data.header.gamma) +
                               ", not " + std::to_string(discount));
    const learning::LearningData prepared = learning::prepare(data);
    const auto v = learning::evaluate_off_policy(prepared, controller);
    std::size_t steps = 0;
    for (const auto& e : data.episodes) steps = std::max(steps, e.decisions.size() / static_cast<std::size_t>(model.agents()));
    // Rewards are recorded at time t + 1 (models/dpomdp/dpomdp_simulator.hpp): eq. 1 on a dataset
    // estimates gamma * sum_t gamma^t r_t; "value" is rescaled to the per-step convention of "exact".
    out["off_policy"] = {{"data", data_file},
                         {"episodes", v.episodes},
                         {"horizon", steps},
                         {"value", v.value / data.header.gamma},
                         {"value_dataset_time", v.value},
                         {"ess", v.effective_sample_size},
                         {"contribution_ess", v.contribution_ess}};
  }
  const std::size_t mc = vm["onpolicy-episodes"].as<std::size_t>();
  if (mc > 0) {
    const int h = horizon > 0 ? horizon : dpomdp::truncation_horizon(model, discount);
    engine::ThreadPool pool(threads_of(vm));
    const auto s = dpomdp::on_policy_value(model, controller, discount, h, mc, vm["seed"].as<std::uint64_t>(), pool);
    out["on_policy"] = {{"episodes", mc},      {"horizon", h},   {"truncated", horizon == 0},
                        {"seed", vm["seed"].as<std::uint64_t>()}, {"mean", s.mean}, {"se", s.se}, {"sd", s.sd}};
  }
  std::cout << out.dump() << "\n";
  if (vm.count("out")) engine::write_file_atomically(vm["out"].as<std::string>(), out.dump(2) + "\n");
  return 0;
}

int run_dpomdp_optimum(const std::vector<std::string>& args) {
  po::options_description options("dpomdp-optimum options");
  options.add_options()
      ("problem", po::value<std::string>()->required(), "problem file (.dpomdp or .dpomdp.gz)")
      ("horizon", po::value<int>()->required(), "steps, >= 1")
      ("discount", po::value<double>(), "discount per step (default: the file's discount line)")
      ("max-policies", po::value<std::uint64_t>()->default_value(10'000'000),
       "refuse a search of more policies of agents 0..N-2 than this");
  po::variables_map vm;
  if (!parse_options("dpomdp-optimum", "--problem FILE --horizon H [--discount G] [--max-policies N]", args, options, vm))
    return 0;
  const std::string problem_file = vm["problem"].as<std::string>();
  const auto model = models::dpomdp::load_dpomdp(problem_file);
  const int horizon = vm["horizon"].as<int>();
  if (horizon < 1) throw UsageError("--horizon must be at least 1");
  const double discount = discount_of(vm, model);
  const std::uint64_t limit = vm["max-policies"].as<std::uint64_t>();
  const std::uint64_t needed = models::dpomdp::enumerated_policies(model, horizon);
  if (needed > limit)
    throw UsageError("the exhaustive search at horizon " + std::to_string(horizon) + " enumerates " +
                     (needed == std::numeric_limits<std::uint64_t>::max() ? std::string("more than 2^64")
                                                                         : std::to_string(needed)) +
                     " policies, more than --max-policies " + std::to_string(limit));
  const auto found = models::dpomdp::optimal_value(model, horizon, discount, limit);
  const nlohmann::json out = {{"problem", {{"file", problem_file}, {"name", model.name}, {"hash", model.hash}}},
                              {"optimum", {{"value", found.value}, {"horizon", horizon}, {"discount", discount}}},
                              {"policies_enumerated", found.policies_enumerated},
                              {"policy_trees", found.trees}};
  std::cout << out.dump() << "\n";
  return 0;
}

int run_dpomdp_sweep(const std::vector<std::string>& args) {
  po::options_description options("dpomdp-sweep options");
  options.add_options()("config", po::value<std::string>()->required(), "sweep config (JSON), e.g. configs/dpomdp.json")(
      "output-dir", po::value<std::string>(), "write the results here instead of the config's output_dir")(
      "threads", po::value<unsigned>()->default_value(1), "worker threads (results do not depend on them)")(
      "reports-only", po::bool_switch(),
      "rewrite summary, estimators, claims and report from the folder's records.jsonl (no cell is run; the "
      "folder's config.json must be this config)");
  po::positional_options_description positional;
  positional.add("config", 1);
  po::variables_map vm;
  if (!parse_options("dpomdp-sweep", "CONFIG [--output-dir DIR] [--threads N] [--reports-only]", args, options, vm,
                     &positional))
    return 0;
  auto config = dpomdp::load_sweep_config(vm["config"].as<std::string>());
  if (vm.count("output-dir")) config.output_dir = vm["output-dir"].as<std::string>();
  engine::ThreadPool pool(threads_of(vm));
  if (vm["reports-only"].as<bool>()) {
    dpomdp::rewrite_reports(config);
    std::cout << "rewrote " << config.output_dir << "/{summary.csv,summary.json,estimators.csv,claims.md,report.md}\n";
    return 0;
  }
  dpomdp::run_sweep(config, pool, std::cerr);
  std::cout << "wrote " << config.output_dir << "/{records.jsonl,summary.csv,summary.json,claims.md,report.md}\n";
  return 0;
}

}  // namespace experiments::cli
