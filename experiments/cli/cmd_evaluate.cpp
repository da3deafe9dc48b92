// `macdec evaluate`: the off-policy value (the paper's eq. 1) of a controller file on a dataset,
// with the effective sample sizes of the importance weights. Prints one JSON object.
#include <fstream>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "experiments/cli/command.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "learning/learning_data.hpp"
#include "learning/off_policy.hpp"

namespace experiments::cli {

int run_evaluate(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  po::options_description options("evaluate options");
  options.add_options()
      ("controller", po::value<std::string>()->required(), "controller file (JSON, from macdec learn)")
      ("data", po::value<std::string>()->required(), "test dataset (JSON Lines), never used for training")
      ("episodes", po::value<long long>()->default_value(-1), "use only the first N episodes")
      ("hash", po::value<std::string>(), "expected scenario hash of the dataset")
      ("out", po::value<std::string>(), "also write the result to this file");
  po::variables_map vm;
  if (!parse_options("evaluate", "--controller FILE --data FILE [options]", args, options, vm)) return 0;
  const std::string controller_file = vm["controller"].as<std::string>();
  const std::string data_file = vm["data"].as<std::string>();
  const std::optional<std::string> hash =
      vm.count("hash") ? std::optional<std::string>(vm["hash"].as<std::string>()) : std::nullopt;

  const learning::JointController controller = learning::load_controller(controller_file);
  learning::Dataset data = learning::load_dataset(data_file, hash);
  const long long episodes = vm["episodes"].as<long long>();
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
  try {
    v = learning::evaluate_off_policy(prepared, controller);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(controller_file + " does not fit " + data_file + ": " + e.what());
  }
  const nlohmann::json out = {{"controller", controller_file},
                              {"data", data_file},
                              {"episodes", v.episodes},
                              {"value", v.value},
                              {"log_abs_value", v.log_abs_value},
                              {"sign", v.sign},
                              {"ess", v.effective_sample_size},
                              {"contribution_ess", v.contribution_ess}};
  std::cout << out.dump() << "\n";
  if (vm.count("out")) {
    std::ofstream file(vm["out"].as<std::string>(), std::ios::trunc);
    if (!file) throw std::runtime_error(vm["out"].as<std::string>() + ": cannot open for writing");
    file << out.dump(2) << "\n";
  }
  return 0;
}

}  // namespace experiments::cli
