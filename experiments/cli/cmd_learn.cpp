// `macdec learn`: PoEM or iSEM on a training dataset (and an evaluation dataset for iSEM's
// selection), writing the joint controller and a JSON log of the run.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/thread_pool.hpp"
#include "engine/atomic_file.hpp"
#include "engine/output_path.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "learning/memory_estimate.hpp"
#include "experiments/cli/command.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/frequency_baseline.hpp"
#include "learning/isem.hpp"
#include "learning/learning_data.hpp"
#include "experiments/data_collection.hpp"
#include "experiments/slot_scorers.hpp"
#include "engine/random_stream.hpp"
#include "models/scenario.hpp"

namespace experiments::cli {

namespace {

namespace po = boost::program_options;
using nlohmann::json;

json value_json(const learning::OffPolicyValue& v) {
  return {{"value", v.value}, {"log_abs_value", v.log_abs_value}, {"sign", v.sign},
          {"ess", v.effective_sample_size}, {"contribution_ess", v.contribution_ess}, {"episodes", v.episodes}};
}

learning::Dataset load_part(const std::string& file, const std::optional<std::string>& hash, long long episodes,
                            const char* option) {
  learning::Dataset d = learning::load_dataset(file, hash);
  if (episodes >= 0) {
    if (static_cast<std::size_t>(episodes) > d.episodes.size())
      throw UsageError(std::string(option) + " " + std::to_string(episodes) + " exceeds the " +
                       std::to_string(d.episodes.size()) + " episodes of " + file);
    d = learning::slice(d, 0, static_cast<std::size_t>(episodes));
  }
  return d;
}

void add_learn_options(po::options_description& options) {
  options.add_options()
      ("algo", po::value<std::string>()->default_value("isem"),
       "poem | isem (PoEM = iSEM with M = 1) | frequency (the baseline: the most frequent macro-action per observation)")
      ("train", po::value<std::string>()->required(), "training dataset (JSON Lines)")
      ("eval", po::value<std::string>(), "evaluation dataset for iSEM's selection (default: the training data)")
      ("train-episodes", po::value<long long>()->default_value(-1), "use only the first N training episodes")
      ("eval-episodes", po::value<long long>()->default_value(-1), "use only the first N evaluation episodes")
      ("hash", po::value<std::string>(), "expected scenario hash of the datasets")
      ("Q", po::value<int>()->default_value(1), "controller nodes per agent, |Q_n|")
      ("M", po::value<int>(), ("iSEM slots (default " + std::to_string(learning::defaults::isem_slots) + "; PoEM: 1)").c_str())
      ("epsilon", po::value<double>()->default_value(learning::defaults::epsilon), "iSEM: resample slots this much worse than the best")
      ("tmax", po::value<int>()->default_value(learning::defaults::t_max), "iSEM: maximum iterations T_max")
      ("epsilon-mode", po::value<std::string>()->default_value(learning::defaults::epsilon_mode),
       "iSEM: epsilon in value units (absolute, the paper) or as a fraction of |v*| (relative)")
      ("select", po::value<std::string>()->default_value("eq1"),
       "iSEM: score slots on the evaluation data by eq1 | wis | wpdis | clipped, or by rollouts (needs --scenario)")
      ("scenario", po::value<std::string>(), "scenario for --select rollouts")
      ("rollouts", po::value<std::size_t>()->default_value(learning::defaults::rollout_episodes), "on-policy episodes per slot score with --select rollouts")
      ("no-restrict", po::bool_switch(), "do not restrict controllers to the initiation sets (the raw paper setting)")
      ("tol", po::value<double>()->default_value(learning::defaults::tolerance), "PoEM: relative gain that stops it")
      ("max-iter", po::value<int>()->default_value(learning::defaults::max_iterations), "PoEM: maximum EM iterations")
      ("chunks", po::value<int>()->default_value(learning::defaults::e_step_chunks), "E-step episode partition (results depend on it, not on threads)")
      ("seed", po::value<std::uint64_t>()->default_value(learning::defaults::seed), "master seed of the Dirichlet(1) samples")
      ("threads", po::value<unsigned>()->default_value(0), "worker threads (0 = all hardware threads)")
      ("out", po::value<std::string>()->required(), "controller file to write (JSON)")
      ("log", po::value<std::string>(), "run log to write (JSON; default <out>.log.json)");
}

// The validated options of one run.
struct LearnSettings {
  std::string algo;
  learning::IsemConfig config;
  std::string selection;
  std::size_t rollouts = 0;
  int nodes = 0;
  unsigned threads = 0;
  std::optional<std::string> hash;
  std::string out_file, log_file;
};

// The iSEM/PoEM configuration from the options (before learning::validate).
learning::IsemConfig read_isem_config(const po::variables_map& vm, const std::string& algo) {
  learning::IsemConfig config;
  config.slots = vm.count("M") ? vm["M"].as<int>() : (algo == "poem" ? learning::poem_slots : learning::defaults::isem_slots);
  if (algo == "poem" && config.slots != learning::poem_slots) throw UsageError("--algo poem runs one slot: drop --M or use --M 1");
  config.epsilon = vm["epsilon"].as<double>();
  config.max_iterations = vm["tmax"].as<int>();
  config.seed = vm["seed"].as<std::uint64_t>();
  config.poem.tolerance = vm["tol"].as<double>();
  config.poem.max_iterations = vm["max-iter"].as<int>();
  config.poem.e_step_chunks = vm["chunks"].as<int>();
  config.restrict_to_initiation_sets = !vm["no-restrict"].as<bool>();
  return config;
}

// All checks that need no input file, in the order the errors are reported.
LearnSettings read_learn_settings(const po::variables_map& vm) {
  LearnSettings s;
  s.algo = vm["algo"].as<std::string>();
  if (s.algo != "poem" && s.algo != "isem" && s.algo != "frequency")
    throw UsageError("--algo must be poem, isem or frequency, not '" + s.algo + "'");
  s.config = read_isem_config(vm, s.algo);
  s.selection = vm["select"].as<std::string>();
  try {
    s.config.epsilon_mode = learning::parse_epsilon_mode(vm["epsilon-mode"].as<std::string>());
    if (s.selection != "rollouts") learning::parse_estimator(s.selection);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (s.selection == "rollouts" && !vm.count("scenario")) throw UsageError("--select rollouts needs --scenario");
  s.rollouts = vm["rollouts"].as<std::size_t>();
  if (s.rollouts < 1 || s.rollouts > 10'000'000) throw UsageError("--rollouts must be in [1, 10000000]");
  s.nodes = vm["Q"].as<int>();
  if (s.nodes < 1 || s.nodes > 1000) throw UsageError("--Q must be in [1, 1000]");
  try {
    learning::validate(s.config);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  s.threads = checked_threads(vm, "threads", true);
  s.hash = vm.count("hash") ? std::optional<std::string>(vm["hash"].as<std::string>()) : std::nullopt;
  s.out_file = vm["out"].as<std::string>();
  s.log_file = vm.count("log") ? vm["log"].as<std::string>() : s.out_file + ".log.json";
  return s;
}

// Both outputs are checked before any work and written together at the end (all or none).
void check_learn_outputs(const po::variables_map& vm, const LearnSettings& s) {
  std::vector<engine::NamedPath> inputs{{"--train", vm["train"].as<std::string>()}};
  if (vm.count("eval")) inputs.push_back({"--eval", vm["eval"].as<std::string>()});
  if (vm.count("scenario")) inputs.push_back({"--scenario", vm["scenario"].as<std::string>()});
  engine::check_outputs({{"--out", s.out_file}, {"--log", s.log_file}}, inputs);
}

struct LearnInputs {
  std::string train_file, eval_file;
  learning::Dataset train, eval;
  learning::LearningData train_data, eval_data;
};

// Loads and checks the datasets and prepares them for learning.
void load_learn_inputs(const po::variables_map& vm, const LearnSettings& s, LearnInputs& in) {
  in.train_file = vm["train"].as<std::string>();
  in.train = load_part(in.train_file, s.hash, vm["train-episodes"].as<long long>(), "--train-episodes");
  in.eval_file = vm.count("eval") ? vm["eval"].as<std::string>() : in.train_file;
  in.eval = vm.count("eval") ? load_part(in.eval_file, s.hash, vm["eval-episodes"].as<long long>(), "--eval-episodes")
                             : in.train;
  const learning::Dataset& train = in.train;
  const learning::Dataset& eval = in.eval;
  if (eval.header.scenario_hash != train.header.scenario_hash || !(eval.header.agents == train.header.agents) ||
      eval.header.gamma != train.header.gamma)
    throw std::runtime_error(in.eval_file + " and " + in.train_file + " come from different scenarios, agents or gamma");
  if (train.episodes.empty()) throw std::runtime_error(in.train_file + ": no training episodes");
  try {
    learning::check_learning_memory(train.header.agents, s.nodes, s.config.slots, s.config.poem.e_step_chunks, "--Q", "--M");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  in.train_data = learning::prepare(train);
  in.eval_data = learning::prepare(eval);
  if (vm.count("scenario"))
    require_scenario_of_data(vm["scenario"].as<std::string>(), "--scenario", train.header.scenario_hash, in.train_file);
}

// Runs iSEM (or PoEM); the frequency baseline needs no run and gets an empty result.
learning::IsemResult run_learning(const po::variables_map& vm, const LearnSettings& s, const LearnInputs& in) {
  engine::ThreadPool pool(s.threads);
  const std::vector<int> node_counts{s.nodes};
  std::optional<models::Scenario> scenario;
  if (vm.count("scenario")) scenario = models::load_scenario(vm["scenario"].as<std::string>());
  // The scorer refers to pool and scenario, so it lives on a copy that does not outlive them.
  learning::IsemConfig config = s.config;
  // Rollouts draw from streams of (seed, slot, iteration) kept apart from the Dirichlet samples'
  // by a purpose tag.
  const std::uint64_t rollouts_tag[] = {0x726f6c6c6f757473ULL};  // "rollouts"
  config.score = slot_scorer(s.selection, in.eval_data, config.restrict_to_initiation_sets,
                             scenario ? &*scenario : nullptr, engine::derive_seed(config.seed, rollouts_tag),
                             s.rollouts, pool);
  return s.algo == "frequency" ? learning::IsemResult{}
                               : learning::run_isem(in.train_data, in.eval_data, node_counts, config, pool);
}

json iterations_json(const learning::IsemResult& result) {
  json iterations = json::array();
  for (const auto& it : result.iterations) {
    json runs = json::array(), slot_values = json::array();
    for (const auto& v : it.slot_values) slot_values.push_back(v.value);
    for (const auto& run : it.runs)
      runs.push_back({{"slot", run.slot},
                      {"poem_iterations", run.poem.iterations},
                      {"poem_converged", run.poem.converged},
                      {"log_objective", run.poem.log_objective},
                      {"eval", value_json(run.value)}});
    iterations.push_back({{"iteration", it.iteration},
                          {"best_slot", it.best_slot},
                          {"best_value", it.best_value.value},
                          {"slot_values", std::move(slot_values)},
                          {"runs", std::move(runs)}});
  }
  return iterations;
}

json learn_log(const LearnSettings& s, const LearnInputs& in, const learning::IsemResult& result, double load_seconds,
               double learn_seconds) {
  const learning::IsemConfig& config = s.config;
  return {
      {"command", "learn"},
      {"program_version", MACDEC_VERSION},
      {"algo", s.algo},
      {"Q", s.nodes},
      {"M", config.slots},
      {"epsilon", config.epsilon},
      {"epsilon_mode", learning::epsilon_mode_name(config.epsilon_mode)},
      {"select", s.selection},
      {"restrict_to_initiation_sets", config.restrict_to_initiation_sets},
      {"tmax", config.max_iterations},
      {"seed", config.seed},
      {"threads", s.threads},
      {"poem", {{"tolerance", config.poem.tolerance}, {"max_iterations", config.poem.max_iterations},
                {"e_step_chunks", config.poem.e_step_chunks}}},
      {"train", {{"file", in.train_file}, {"episodes", in.train.episodes.size()},
                 {"scenario_hash", in.train.header.scenario_hash}, {"rho", in.train.header.rho},
                 {"r_min", in.train_data.r_min}}},
      {"eval", {{"file", in.eval_file}, {"episodes", in.eval.episodes.size()}}},
      {"iterations", iterations_json(result)},
      {"converged", result.converged},
      {"best", {{"slot", result.best_slot}, {"eval", value_json(result.best_value)}}},
      {"controller", s.out_file},
      {"time_seconds", {{"load", load_seconds}, {"learn", learn_seconds}}},
  };
}

// The best controller, stamped with the training data's scenario and agent types.
learning::JointController best_controller(const LearnSettings& s, const LearnInputs& in,
                                          const learning::IsemResult& result) {
  learning::JointController best =
      s.algo == "frequency" ? learning::frequency_controller(in.train_data, in.train_data.valid) : result.best;
  best.scenario_hash = in.train.header.scenario_hash;
  for (const auto& a : in.train.header.agents) best.agent_types.push_back(a.type);
  return best;
}

}  // namespace

int run_learn(const std::vector<std::string>& args) {
  po::options_description options("learn options");
  add_learn_options(options);
  po::variables_map vm;
  if (!parse_options("learn", "--train FILE [--eval FILE] --out FILE [options]", args, options, vm)) return 0;
  const LearnSettings s = read_learn_settings(vm);
  check_learn_outputs(vm, s);

  const auto t0 = std::chrono::steady_clock::now();
  LearnInputs in;
  load_learn_inputs(vm, s, in);
  const auto t1 = std::chrono::steady_clock::now();
  const learning::IsemResult result = run_learning(vm, s, in);
  const auto t2 = std::chrono::steady_clock::now();
  const double load_seconds = std::chrono::duration<double>(t1 - t0).count();
  const double learn_seconds = std::chrono::duration<double>(t2 - t1).count();

  engine::OutputSet outputs;
  outputs.add(s.out_file, learning::controller_to_json(best_controller(s, in, result)));
  outputs.add(s.log_file, learn_log(s, in, result, load_seconds, learn_seconds).dump(2) + "\n");
  outputs.commit();
  std::cout << s.algo << ": best slot " << result.best_slot << ", V(D_eval) = " << result.best_value.value << " (ESS "
            << result.best_value.effective_sample_size << "), " << result.iterations.size() << " iterations, "
            << learn_seconds << " s; wrote " << s.out_file << " and " << s.log_file << "\n";
  return 0;
}

}  // namespace experiments::cli
