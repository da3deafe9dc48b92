#pragma once
// The command-line program's subcommands. Each lives in its own cmd_*.cpp and is listed
// once in commands.cpp.
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

namespace experiments::cli {

// Bad arguments: reported as one line, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

std::span<const Command> commands();

// Parses `args` into `vm` with a --help flag added. Returns false when --help was asked for
// (the help text has been printed). Throws UsageError on unknown or malformed options.
bool parse_options(const std::string& command, const std::string& usage, const std::vector<std::string>& args,
                   boost::program_options::options_description& options, boost::program_options::variables_map& vm,
                   const boost::program_options::positional_options_description* positional = nullptr);

}  // namespace experiments::cli
