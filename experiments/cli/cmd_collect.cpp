// `macdec collect`: K episodes of a scenario under the behaviour (or another built-in) policy,
// or under a controller file epsilon-mixed with uniform valid macro-actions (--controller,
// --epsilon; experiments/sar_episode_source.hpp), written as a dataset (JSON Lines, learning/DATASET_FORMAT.md). The file is identical byte
// for byte whatever the thread count, and appears only when complete.
#include <algorithm>
#include <iostream>

#include "engine/io/output_path.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "experiments/cli/scenario_path.hpp"
#include "models/scenario.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/progress.hpp"
#include "experiments/sar_episode_source.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/memory_estimate.hpp"

namespace experiments::cli {

bool has_problem_option(const std::vector<std::string>& args);  // experiments/dpomdp/dpomdp_commands.cpp
int run_dpomdp_collect(const std::vector<std::string>& args);

namespace {

// The dataset is held in memory and written as one text: refuse a -K that cannot fit before
// the episodes run, with the estimate (from the first episodes, collected here and dropped).
void check_collection_memory(const models::Scenario& scenario, const CollectionRequest& request, engine::ThreadPool& pool) {
  CollectionRequest probe = request;
  probe.episodes = std::min<std::size_t>(request.episodes, 4);
  if (probe.episodes == request.episodes) return;  // no more than the probe itself
  const learning::Dataset sample = collect_dataset(scenario, "probe", probe, pool);
  double bytes = 0.0;
  for (const auto& e : sample.episodes)
    // In memory, plus its line of text (at most ~64 characters per decision, ~40 per reward).
    bytes += static_cast<double>(sizeof e) + static_cast<double>(e.decisions.size()) * (sizeof(e.decisions[0]) + 64.0) +
             static_cast<double>(e.rewards.size()) * (sizeof(e.rewards[0]) + 40.0);
  const double per_episode = bytes / static_cast<double>(sample.episodes.size());
  const double need = per_episode * static_cast<double>(request.episodes), have = learning::physical_memory_bytes();
  if (need > have)
    throw UsageError("-K " + std::to_string(request.episodes) + ": collecting would need about " +
                     learning::format_bytes(need) + " (about " + learning::format_bytes(per_episode) +
                     " per episode, held in memory and written as text), more than the " +
                     learning::format_bytes(have) + " of this machine; collect fewer episodes per file (--first-episode)");
}

}  // namespace

int run_collect(const std::vector<std::string>& args) {
  if (has_problem_option(args)) return run_dpomdp_collect(args);  // a Dec-POMDP problem file
  namespace po = boost::program_options;
  po::options_description options("collect options");
  options.add_options()("scenario", po::value<std::string>()->default_value("configs/scenarios/sar.json"),
                        "scenario JSON")("policy", po::value<std::string>()->default_value("behaviour"),
                                         "random | expert | behaviour (or controller, with --controller)")(
      "rho", po::value<double>()->default_value(0.85), "expert share of the behaviour policy, in [0, 1]")(
      "controller", po::value<std::string>(), "collect with this controller file (JSON, from macdec learn)")(
      "epsilon", po::value<double>(), "--controller: share of uniformly random valid macro-actions, in [0, 1] (0)")(
      "episodes,K", po::value<std::size_t>()->required(), "number of episodes K")(
      "seed", po::value<std::uint64_t>()->default_value(1), "master seed")(
      "first-episode", po::value<std::size_t>()->default_value(0), "index of the first episode")(
      "threads", po::value<unsigned>()->default_value(engine::ThreadPool::hardware_threads()), "worker threads")(
      "out,o", po::value<std::string>()->required(), "dataset file to write (.jsonl)");
  po::variables_map vm;
  if (!parse_options("collect", "--episodes K --out FILE [options]", args, options, vm)) return 0;

  CollectionRequest request;
  request.scenario_path = resolve_scenario_path(vm["scenario"].as<std::string>());
  request.policy = vm["policy"].as<std::string>();
  request.rho = vm["rho"].as<double>();
  request.seed = vm["seed"].as<std::uint64_t>();
  request.episodes = vm["episodes"].as<std::size_t>();
  request.first_episode = vm["first-episode"].as<std::size_t>();
  const unsigned threads = checked_threads(vm);
  checked_count(vm, "episodes", 1, 100'000'000);
  check_episode_range(request.first_episode, request.episodes, "first-episode", "episodes");
  if (!(request.rho >= 0.0 && request.rho <= 1.0)) throw UsageError("--rho must be in [0, 1]");
  if (request.episodes == 0) throw UsageError("--episodes must be at least 1");
  const bool with_controller = vm.count("controller") > 0;
  if (with_controller) {
    if (!vm["policy"].defaulted() && request.policy != "controller")
      throw UsageError("--controller collects with the controller: --policy must be left out (or be controller)");
    if (!vm["rho"].defaulted()) throw UsageError("--rho goes with --policy behaviour, not with --controller");
    if (request.first_episode != 0) throw UsageError("--first-episode goes with the built-in policies, not --controller");
  } else {
    if (vm.count("epsilon")) throw UsageError("--epsilon goes with --controller FILE");
    if (request.policy != "random" && request.policy != "expert" && request.policy != "behaviour")
      throw UsageError(request.policy == "controller" ? "--policy controller needs --controller FILE"
                                                      : "--policy must be random, expert or behaviour");
  }
  const double epsilon = vm.count("epsilon") ? vm["epsilon"].as<double>() : 0.0;
  if (!(epsilon >= 0.0 && epsilon <= 1.0)) throw UsageError("--epsilon must be in [0, 1]");

  const std::string out = vm["out"].as<std::string>();
  // Everything that can be refused is refused before the episodes run.
  std::vector<engine::NamedPath> inputs{{"--scenario", request.scenario_path}};
  if (with_controller) inputs.push_back({"--controller", vm["controller"].as<std::string>()});
  engine::check_outputs({{"--out", out}}, inputs);
  const models::Scenario scenario = models::load_scenario(request.scenario_path);
  require_victims(scenario);
  const std::string hash = scenario_hash(request.scenario_path);
  for (const std::string& w : scenario_warnings(scenario)) std::cerr << "macdec collect: warning: " << w << "\n";

  engine::ThreadPool pool(threads);
  check_collection_memory(scenario, request, pool);
  learning::Dataset data;
  if (with_controller) {
    const std::string file = vm["controller"].as<std::string>();
    const learning::JointController controller = learning::load_controller(file);
    if (!controller.scenario_hash.empty() && controller.scenario_hash != hash)
      throw std::runtime_error(file + " was learned on scenario " + controller.scenario_hash + " but " +
                               request.scenario_path + " is scenario " + hash);
    const SarEpisodeSource source(scenario, hash);
    try {
      data = source.run(controller, epsilon, request.seed, 0, pool);  // checks the fit before any episode runs
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file + " does not fit " + request.scenario_path + ": " + e.what());
    }
    data = source.run(controller, epsilon, request.seed, request.episodes, pool);
  } else {
    Progress progress("collect", request.episodes, std::cerr);
    data = collect_dataset(scenario, hash, request, pool, [&](std::size_t done) { progress.update(done); });
  }
  learning::save_dataset(data, out);
  std::size_t decisions = 0;
  for (const auto& e : data.episodes) decisions += e.decisions.size();
  std::cout << "wrote " << out << ": " << data.episodes.size() << " episodes, " << decisions
            << " decisions, scenario " << data.header.scenario_name << " (" << data.header.scenario_hash << ")\n";
  return 0;
}

}  // namespace experiments::cli
