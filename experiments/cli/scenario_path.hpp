#pragma once
// Where a --scenario argument is found: experiments/scenario_files.hpp (the same rules as a
// sweep config's built-in scenario names).
#include <string>

namespace experiments::cli {

std::string resolve_scenario_path(const std::string& arg);

}  // namespace experiments::cli
