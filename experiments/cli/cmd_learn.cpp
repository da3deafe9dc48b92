// `macdec learn`: any registered learner (learning/learner_registry.hpp) on a training dataset (and
// an evaluation dataset for iSEM's selection), writing the joint controller and a JSON log of the
// run. A learner's fields are given as `--set SECTION.FIELD=VALUE` (the names of a sweep config's
// sections) or, for PoEM and iSEM, with the named options below.
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/io/atomic_file.hpp"
#include "engine/io/output_path.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "experiments/cli/scenario_path.hpp"
#include "experiments/learn_request.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/learner_registry.hpp"
#include "learning/learning_data.hpp"
#include "learning/memory_estimate.hpp"
#include "experiments/data_collection.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/scenario.hpp"

namespace experiments::cli {

namespace {

namespace po = boost::program_options;
using nlohmann::json;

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

// The named options of PoEM's and iSEM's fields: option -> section.field.
struct NamedField {
  const char* option;
  const char* section;
  const char* field;
};
constexpr NamedField kNamedFields[] = {
    {"epsilon", "isem", "epsilon"},       {"tmax", "isem", "t_max"},          {"epsilon-mode", "isem", "epsilon_mode"},
    {"rollouts", "isem", "rollout_episodes"}, {"tol", "poem", "tolerance"}, {"max-iter", "poem", "max_iterations"},
    {"chunks", "poem", "e_step_chunks"},
};

std::string learner_help() {
  std::string out = "learner: ";
  for (const learning::Learner* l : learning::learners()) out += (out.size() > 9 ? " | " : "") + l->name();
  return out + " (`macdec learn --list-fields` lists each one's fields)";
}

void add_learn_options(po::options_description& options) {
  options.add_options()
      ("algo", po::value<std::string>()->default_value("isem"), learner_help().c_str())
      ("set", po::value<std::vector<std::string>>()->composing(),
       "a learner field, SECTION.FIELD=VALUE (repeatable), e.g. --set awr.beta=2 (VALUE is JSON: a number, true, "
       "false, or a word)")
      ("list-fields", po::bool_switch(), "print every learner's fields with their defaults and exit")
      ("train", po::value<std::string>(), "training dataset (JSON Lines)")
      ("eval", po::value<std::string>(), "evaluation dataset for iSEM's selection (default: the training data)")
      ("train-episodes", po::value<long long>()->default_value(-1), "use only the first N training episodes")
      ("eval-episodes", po::value<long long>()->default_value(-1), "use only the first N evaluation episodes")
      ("hash", po::value<std::string>(), "expected scenario hash of the datasets")
      ("Q", po::value<int>()->default_value(1), "controller nodes per agent, |Q_n|")
      ("M", po::value<int>(), ("iSEM slots (default " + std::to_string(learning::defaults::isem_slots) + "; PoEM: 1)").c_str())
      ("epsilon", po::value<double>(), "iSEM: resample slots this much worse than the best (isem.epsilon, 0.05)")
      ("tmax", po::value<std::int64_t>(), "iSEM: maximum iterations T_max (isem.t_max, 10)")
      ("epsilon-mode", po::value<std::string>(),
       "iSEM: epsilon in value units (absolute, the paper) or as a fraction of |v*| (relative)")
      ("select", po::value<std::string>(),
       "iSEM: score slots on the evaluation data by eq1 | wis | wpdis | clipped, or by rollouts (needs --scenario or --problem)")
      ("scenario", po::value<std::string>(), "scenario for learners that simulate (mcem, rowsearch, --select rollouts)")
      ("problem", po::value<std::string>(),
       ".dpomdp problem for learners that simulate, instead of --scenario (with --horizon; the data's discount)")
      ("horizon", po::value<int>(), "--problem: steps per simulated episode, >= 1 (the data's horizon)")
      ("rollouts", po::value<std::int64_t>(), "on-policy episodes per slot score with --select rollouts (isem.rollout_episodes, 200)")
      ("no-restrict", po::bool_switch(), "do not restrict controllers to the initiation sets (the raw paper setting)")
      ("tol", po::value<double>(), "PoEM: relative gain that stops it (poem.tolerance, 1e-6)")
      ("max-iter", po::value<std::int64_t>(), "PoEM: maximum EM iterations (poem.max_iterations, 300)")
      ("chunks", po::value<std::int64_t>(), "E-step episode partition (poem.e_step_chunks, 8; results depend on it, not on threads)")
      ("seed", po::value<std::uint64_t>()->default_value(learning::defaults::seed), "master seed of the learner's random draws")
      ("threads", po::value<unsigned>()->default_value(0), "worker threads (0 = all hardware threads)")
      ("out", po::value<std::string>(), "controller file to write (JSON)")
      ("log", po::value<std::string>(), "run log to write (JSON; default <out>.log.json)");
}

void print_fields() {
  for (const learning::Learner* l : learning::learners()) {
    std::cout << l->name() << ": " << l->label() << (l->beyond_paper() ? " (beyond the paper)" : "")
              << (l->needs_simulator() ? ", simulates (needs --scenario or --problem)" : "") << "\n";
    for (const auto& f : l->fields())
      std::cout << "  --set " << f.key() << "=VALUE   " << f.help << " (default " << f.default_text << ")\n";
  }
}

// One --set SECTION.FIELD=VALUE into `fields`. VALUE is read as JSON, else as a string.
void add_field(json& fields, const std::string& item) {
  const auto eq = item.find('='), dot = item.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
    throw UsageError("--set expects SECTION.FIELD=VALUE, got '" + item + "'");
  const std::string section = item.substr(0, dot), field = item.substr(dot + 1, eq - dot - 1), text = item.substr(eq + 1);
  json value = json::parse(text, nullptr, false);
  if (value.is_discarded() || value.is_object() || value.is_array()) value = text;
  if (fields.contains(section) && fields[section].contains(field))
    throw UsageError("--set gives " + section + "." + field + " twice");
  fields[section][field] = std::move(value);
}

// The request from the options (fields not yet parsed: prepare_learn does it).
LearnRequest read_request(const po::variables_map& vm) {
  LearnRequest r;
  r.learner = vm["algo"].as<std::string>();
  const learning::Learner* learner = learning::find_learner(r.learner);
  if (learner == nullptr)
    throw UsageError("--algo must be one of " + learning::learner_names() + ", not '" + r.learner + "'");
  r.fields_source = "command line";
  if (vm.count("set"))
    for (const auto& item : vm["set"].as<std::vector<std::string>>()) add_field(r.fields, item);
  const auto sections = learner->sections();
  for (const NamedField& f : kNamedFields) {
    if (!vm.count(f.option)) continue;
    if (std::find(sections.begin(), sections.end(), f.section) == sections.end())
      throw UsageError(std::string("--") + f.option + " sets " + f.section + "." + f.field + ", which learner " +
                       r.learner + " does not read");
    if (r.fields.contains(f.section) && r.fields[f.section].contains(f.field))
      throw UsageError(std::string("--") + f.option + " and --set " + f.section + "." + f.field + " both given");
    const auto& v = vm[f.option].value();
    if (const auto* d = boost::any_cast<double>(&v)) r.fields[f.section][f.field] = *d;
    else if (const auto* i = boost::any_cast<std::int64_t>(&v)) r.fields[f.section][f.field] = *i;
    else r.fields[f.section][f.field] = boost::any_cast<std::string>(v);
  }
  if (vm.count("select")) {
    r.selection = vm["select"].as<std::string>();
    if (r.selection == "rollouts" && !vm.count("scenario") && !vm.count("problem"))
      throw UsageError("--select rollouts needs --scenario (or --problem)");
  }
  r.nodes = vm["Q"].as<int>();
  if (r.nodes < 1 || r.nodes > 1000) throw UsageError("--Q must be in [1, 1000]");
  if (vm.count("M")) r.slots = vm["M"].as<int>();
  if (r.learner == "poem" && r.slots && *r.slots != learning::poem_slots)
    throw UsageError("--algo poem runs one slot: drop --M or use --M 1");
  r.seed = vm["seed"].as<std::uint64_t>();
  r.restrict_to_initiation_sets = !vm["no-restrict"].as<bool>();
  return r;
}

struct LearnInputs {
  std::string train_file, eval_file;
  learning::Dataset train, eval;
  learning::LearningData train_data, eval_data;
};

// Loads and checks the datasets and prepares them for learning.
void load_learn_inputs(const po::variables_map& vm, const std::optional<std::string>& hash, const LearnRequest& r,
                       const PreparedLearn& p, LearnInputs& in) {
  in.train_file = vm["train"].as<std::string>();
  in.train = load_part(in.train_file, hash, vm["train-episodes"].as<long long>(), "--train-episodes");
  in.eval_file = vm.count("eval") ? vm["eval"].as<std::string>() : in.train_file;
  in.eval = vm.count("eval") ? load_part(in.eval_file, hash, vm["eval-episodes"].as<long long>(), "--eval-episodes")
                             : in.train;
  const learning::Dataset& train = in.train;
  const learning::Dataset& eval = in.eval;
  if (eval.header.scenario_hash != train.header.scenario_hash || !(eval.header.agents == train.header.agents) ||
      eval.header.gamma != train.header.gamma)
    throw std::runtime_error(in.eval_file + " and " + in.train_file + " come from different scenarios, agents or gamma");
  if (train.episodes.empty()) throw std::runtime_error(in.train_file + ": no training episodes");
  const int chunks = r.fields.contains("poem") && r.fields["poem"].contains("e_step_chunks")
                         ? r.fields["poem"]["e_step_chunks"].get<int>()
                         : learning::defaults::e_step_chunks;
  try {
    learning::check_learning_memory(train.header.agents, r.nodes, p.slots, chunks, "--Q", "--M");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  in.train_data = learning::prepare(train);
  in.eval_data = learning::prepare(eval);
  if (vm.count("scenario"))
    require_scenario_of_data(vm["scenario"].as<std::string>(), "--scenario", train.header.scenario_hash, in.train_file);
}

json learn_log(const LearnRequest& r, const PreparedLearn& p, const LearnInputs& in, const learning::LearnerResult& result,
               unsigned threads, const std::string& out_file, double load_seconds, double learn_seconds) {
  json log = {
      {"command", "learn"},
      {"program_version", MACDEC_VERSION},
      {"algo", r.learner},
      {"Q", r.nodes},
      {"seed", r.seed},
      {"threads", threads},
      {"restrict_to_initiation_sets", r.restrict_to_initiation_sets},
      {"fields", p.settings->to_json()},
      {"train", {{"file", in.train_file}, {"episodes", in.train.episodes.size()},
                 {"scenario_hash", in.train.header.scenario_hash}, {"rho", in.train.header.rho},
                 {"r_min", in.train_data.r_min}}},
      {"eval", {{"file", in.eval_file}, {"episodes", in.eval.episodes.size()}}},
      {"simulated_episodes", result.simulated_episodes},
      {"controller", out_file},
      {"time_seconds", {{"load", load_seconds}, {"learn", learn_seconds}}},
  };
  for (const auto& [key, value] : result.log.items()) log[key] = value;
  return log;
}

}  // namespace

int run_learn(const std::vector<std::string>& args) {
  po::options_description options("learn options");
  add_learn_options(options);
  po::variables_map vm;
  if (!parse_options("learn", "--train FILE [--eval FILE] --out FILE [--algo NAME] [--set SECTION.FIELD=VALUE ...]",
                     args, options, vm))
    return 0;
  if (vm["list-fields"].as<bool>()) {
    print_fields();
    return 0;
  }
  if (!vm.count("train")) throw UsageError("the option '--train' is required but missing");
  if (!vm.count("out")) throw UsageError("the option '--out' is required but missing");
  const LearnRequest request = read_request(vm);
  PreparedLearn prepared;
  try {
    prepared = prepare_learn(request);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  } catch (const engine::InputError& e) {  // a field of --set or of a named option
    throw UsageError(e.what());
  }
  if (vm.count("scenario") && vm.count("problem")) throw UsageError("give --scenario or --problem, not both");
  if (vm.count("horizon") != vm.count("problem")) throw UsageError("--problem and --horizon go together");
  if (vm.count("horizon") && vm["horizon"].as<int>() < 1) throw UsageError("--horizon must be >= 1");
  if (prepared.needs_simulator && !vm.count("scenario") && !vm.count("problem"))
    throw UsageError("--algo " + request.learner + (prepared.selection == "rollouts" ? " --select rollouts" : "") +
                     " simulates: it needs --scenario (or --problem with --horizon)");
  const unsigned threads = checked_threads(vm, "threads", true);
  const std::optional<std::string> hash =
      vm.count("hash") ? std::optional<std::string>(vm["hash"].as<std::string>()) : std::nullopt;
  const std::string out_file = vm["out"].as<std::string>();
  const std::string log_file = vm.count("log") ? vm["log"].as<std::string>() : out_file + ".log.json";
  // Both outputs are checked before any work and written together at the end (all or none).
  std::vector<engine::NamedPath> inputs{{"--train", vm["train"].as<std::string>()}};
  if (vm.count("eval")) inputs.push_back({"--eval", vm["eval"].as<std::string>()});
  if (vm.count("scenario")) inputs.push_back({"--scenario", vm["scenario"].as<std::string>()});
  if (vm.count("problem")) inputs.push_back({"--problem", vm["problem"].as<std::string>()});
  engine::check_outputs({{"--out", out_file}, {"--log", log_file}}, inputs);

  const auto t0 = std::chrono::steady_clock::now();
  LearnInputs in;
  load_learn_inputs(vm, hash, request, prepared, in);
  std::optional<models::Scenario> scenario;
  if (vm.count("scenario")) scenario = models::load_scenario(resolve_scenario_path(vm["scenario"].as<std::string>()));
  const auto t1 = std::chrono::steady_clock::now();
  engine::ThreadPool pool(threads);
  learning::LearnerResult result;
  if (vm.count("problem")) {
    // A .dpomdp problem's simulator: the data must come from it; its discount is the data's.
    const std::string problem_file = vm["problem"].as<std::string>();
    const auto model = models::dpomdp::load_dpomdp(problem_file);
    if (in.train.header.scenario_hash != model.hash)  // named by file here; run_learn_request checks it too
      throw std::runtime_error(in.train_file + " was collected on problem " + in.train.header.scenario_hash + " but " +
                               problem_file + " is problem " + model.hash);
    result = run_learn_request(request, prepared, in.train, in.train_data, in.eval_data, model,
                               vm["horizon"].as<int>(), pool);
  } else {
    result = run_learn_request(request, prepared, in.train, in.train_data, in.eval_data, scenario ? &*scenario : nullptr,
                               pool);
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double load_seconds = std::chrono::duration<double>(t1 - t0).count();
  const double learn_seconds = std::chrono::duration<double>(t2 - t1).count();

  engine::OutputSet outputs;
  outputs.add(out_file, learning::controller_to_json(result.controller));
  outputs.add(log_file,
              learn_log(request, prepared, in, result, threads, out_file, load_seconds, learn_seconds).dump(2) + "\n");
  outputs.commit();
  std::cout << request.learner << (prepared.selection.empty() ? "" : " (select by " + prepared.selection + ")") << ": ";
  if (result.eval_value) std::cout << "V(D_eval) = " << *result.eval_value << ", ";
  if (result.simulated_episodes > 0) std::cout << result.simulated_episodes << " simulated episodes, ";
  std::cout << learn_seconds << " s; wrote " << out_file << " and " << log_file << "\n";
  return 0;
}

}  // namespace experiments::cli
