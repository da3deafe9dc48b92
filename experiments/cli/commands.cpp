#include <array>

#include "experiments/cli/command.hpp"

namespace experiments::cli {

int run_demo(const std::vector<std::string>& args);

std::span<const Command> commands() {
  static const std::array table{
      Command{"demo", "engine demo: a robot on arcs through a region, events and guard crossings", run_demo},
  };
  return table;
}

}  // namespace experiments::cli
