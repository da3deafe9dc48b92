#include <iostream>

#include "experiments/cli/command.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "engine/json_input.hpp"

namespace experiments::cli {

namespace po = boost::program_options;

bool parse_options(const std::string& command, const std::string& usage, const std::vector<std::string>& args,
                   po::options_description& options, po::variables_map& vm,
                   const po::positional_options_description* positional) {
  options.add_options()("help,h", "show this help");
  try {
    auto parser = po::command_line_parser(args).options(options);
    if (positional) parser.positional(*positional);
    const po::parsed_options parsed = parser.run();
    refuse_negative_unsigned(parsed, options);
    // Paths and names end up in JSON outputs (logs, configs, traces), which must be UTF-8.
    for (const auto& o : parsed.options)
      for (const auto& v : o.value)
        if (const std::string problem = engine::utf8_problem(v); !problem.empty())
          throw UsageError((o.position_key >= 0 ? o.string_key : "--" + o.string_key) +
                           ": expected valid UTF-8 (paths and names are recorded in JSON outputs), got " + problem);
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: macdec " << command << " " << usage << "\n\n" << options << "\n";
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  return true;
}

}  // namespace experiments::cli
