// `macdec simulate`: runs N episodes of a scenario with a built-in policy and prints a summary
// (mean discounted return, victims saved and lost, episode length, decisions per robot);
// --trace FILE writes one episode in full as JSON (models/trace_format.md).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "engine/io/output_path.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "experiments/cli/scenario_path.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/cli/command.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"
#include "models/trace.hpp"

namespace experiments::cli {

namespace {

struct Stat {
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  void add(double x) {
    sum += x;
    sum_sq += x * x;
    ++n;
  }
  double mean() const { return n ? sum / n : 0.0; }
  double standard_error() const {
    if (n < 2) return 0.0;
    const double var = (sum_sq - sum * sum / n) / (n - 1);
    return std::sqrt(std::max(0.0, var) / n);
  }
};

namespace po = boost::program_options;

void add_simulate_options(po::options_description& options) {
  options.add_options()("scenario", po::value<std::string>()->default_value("sar"),
                        "scenario file, or a name in configs/scenarios (sar, sar-obstacles)")(
      "episodes,n", po::value<int>()->default_value(100), "number of episodes")(
      "seed", po::value<std::uint64_t>()->default_value(1), "master seed")(
      "first", po::value<std::uint64_t>()->default_value(0), "index of the first episode")(
      "policy", po::value<std::string>()->default_value("random"), "random | expert | behaviour")(
      "rho", po::value<double>()->default_value(0.85, "0.85"), "behaviour policy: share of the expert, in [0, 1]")(
      "threads", po::value<unsigned>()->default_value(1), "worker threads (results do not depend on it)")(
      "fixed-step", po::value<double>(), "run the fixed-step reference with this step (s) instead")(
      "trace", po::value<std::string>(), "write one episode in full as JSON to this file")(
      "trace-episode", po::value<std::uint64_t>(), "episode to trace (default: the first)");
}

// The validated options of one run.
struct SimulateSettings {
  int episodes = 0;
  double rho = 0.0;
  std::string policy_name;
  unsigned threads = 0;
  models::RunOptions run_options;
  std::uint64_t seed = 0, first = 0;
  std::string scenario_file;
};

// All checks that need no input file (and the --trace output check), in the order the errors
// are reported.
SimulateSettings read_simulate_settings(const po::variables_map& vm) {
  SimulateSettings s;
  s.episodes = vm["episodes"].as<int>();
  if (s.episodes < 1 || s.episodes > 100'000'000) throw UsageError("--episodes must be in [1, 100000000]");
  s.rho = vm["rho"].as<double>();
  if (!(s.rho >= 0.0 && s.rho <= 1.0)) throw UsageError("--rho must be in [0, 1]");
  s.policy_name = vm["policy"].as<std::string>();
  if (s.policy_name != "random" && s.policy_name != "expert" && s.policy_name != "behaviour")
    throw UsageError("--policy must be random, expert or behaviour");
  s.threads = checked_threads(vm);
  if (vm.count("fixed-step")) {
    s.run_options.fixed_step = true;
    s.run_options.step = vm["fixed-step"].as<double>();
    if (!(s.run_options.step > 0.0 && s.run_options.step <= 1.0)) throw UsageError("--fixed-step must be in (0, 1]");
  }
  s.seed = vm["seed"].as<std::uint64_t>();
  s.first = vm["first"].as<std::uint64_t>();
  check_episode_range(s.first, static_cast<std::uint64_t>(s.episodes), "first", "episodes");
  if (vm.count("trace-episode")) check_episode_range(vm["trace-episode"].as<std::uint64_t>(), 1, "trace-episode", "episodes");
  s.scenario_file = resolve_scenario_path(vm["scenario"].as<std::string>());
  if (vm.count("trace")) engine::check_outputs({{"--trace", vm["trace"].as<std::string>()}}, {{"--scenario", s.scenario_file}});
  return s;
}

// Episodes in contiguous chunks, one Simulator per chunk; results by index.
void run_episodes(const SimulateSettings& s, const models::Scenario& scenario, const models::PolicyFactory& factory,
                  std::vector<models::EpisodeSummary>& summaries) {
  engine::ThreadPool pool(s.threads);
  const std::size_t chunks = std::min<std::size_t>(summaries.size(), 4 * static_cast<std::size_t>(s.threads));
  pool.parallel_for(chunks, [&](std::size_t c) {
    models::Simulator sim(scenario);
    const std::unique_ptr<models::Policy> policy = factory();
    models::EpisodeResult out;
    for (std::size_t i = c * summaries.size() / chunks; i < (c + 1) * summaries.size() / chunks; ++i) {
      sim.run(s.seed, s.first + i, *policy, s.run_options, out);
      summaries[i] = out.summary;
    }
  });
}

void write_trace(const po::variables_map& vm, const SimulateSettings& s, const models::Scenario& scenario,
                 const models::PolicyFactory& factory) {
  const std::uint64_t k = vm.count("trace-episode") ? vm["trace-episode"].as<std::uint64_t>() : s.first;
  models::Simulator sim(scenario);
  const std::unique_ptr<models::Policy> policy = factory();
  models::TraceRecorder trace;
  models::RunOptions o = s.run_options;
  o.observer = &trace;
  sim.run(s.seed, k, *policy, o);
  trace.write(vm["trace"].as<std::string>());
}

void print_summary(const SimulateSettings& s, const models::Scenario& scenario,
                   const std::vector<models::EpisodeSummary>& summaries, double wall) {
  Stat ret, saved, lost, alive, length;
  std::vector<Stat> decisions(static_cast<std::size_t>(scenario.robot_count()));
  long long attempts = 0, successes = 0;
  for (const auto& e : summaries) {
    ret.add(e.discounted_return);
    saved.add(e.saved);
    lost.add(e.lost);
    alive.add(e.alive);
    length.add(e.length);
    for (std::size_t r = 0; r < decisions.size(); ++r) decisions[r].add(e.decisions[r]);
    attempts += e.communication_attempts;
    successes += e.communication_successes;
  }
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "scenario " << scenario.name << " (" << scenario.source << "), policy " << s.policy_name;
  if (s.policy_name == "behaviour") std::cout << " rho=" << s.rho;
  std::cout << ", seed " << s.seed << ", episodes " << s.first << ".." << s.first + static_cast<std::uint64_t>(s.episodes)
            << (s.run_options.fixed_step ? ", fixed-step reference" : "") << "\n";
  std::cout << "  mean discounted return  " << ret.mean() << " +- " << ret.standard_error() << " (s.e.)\n";
  std::cout << "  victims saved / lost / alive at end  " << saved.mean() << " / " << lost.mean() << " / "
            << alive.mean() << " (of " << scenario.victims.count << ")\n";
  std::cout << "  episode length  " << length.mean() << " s\n";
  std::cout << "  decisions per robot ";
  for (std::size_t r = 0; r < decisions.size(); ++r)
    std::cout << " " << r << ":" << scenario.robot_type(static_cast<int>(r)).name() << "=" << decisions[r].mean();
  std::cout << "\n  communication  " << attempts << " attempts, success rate "
            << (attempts ? static_cast<double>(successes) / static_cast<double>(attempts) : 0.0) << "\n";
  std::cout << std::setprecision(3) << "  wall time " << wall << " s, " << (wall > 0 ? s.episodes / wall : 0.0)
            << " episodes/s on " << s.threads << " thread(s)\n";
}

}  // namespace

int run_simulate(const std::vector<std::string>& args) {
  po::options_description options("simulate options");
  add_simulate_options(options);
  po::variables_map vm;
  if (!parse_options("simulate", "[--scenario S] [--episodes N] [--seed S] [--policy P] [--rho R] [--trace FILE]", args,
                     options, vm))
    return 0;
  const SimulateSettings s = read_simulate_settings(vm);
  const models::Scenario scenario = models::load_scenario(s.scenario_file);
  require_victims(scenario);
  for (const std::string& w : scenario_warnings(scenario)) std::cerr << "macdec simulate: warning: " << w << "\n";
  const models::PolicyFactory factory = models::builtin_policy_factory(s.policy_name, scenario, s.rho);

  std::vector<models::EpisodeSummary> summaries(static_cast<std::size_t>(s.episodes));
  const auto t0 = std::chrono::steady_clock::now();
  run_episodes(s, scenario, factory, summaries);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (vm.count("trace")) write_trace(vm, s, scenario, factory);
  print_summary(s, scenario, summaries, wall);
  return 0;
}

}  // namespace experiments::cli
