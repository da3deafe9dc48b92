#include "experiments/cli/scenario_path.hpp"

#include "experiments/scenario_files.hpp"

namespace experiments::cli {

std::string resolve_scenario_path(const std::string& arg) { return experiments::resolve_scenario_path(arg); }

}  // namespace experiments::cli
