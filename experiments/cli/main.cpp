// macdec: one program, one subcommand per job (simulate, collect, learn, evaluate, sweep, render).
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "engine/json_input.hpp"
#include "engine/io/temp_files.hpp"
#include "experiments/cli/command.hpp"

namespace {

void print_usage(std::ostream& out) {
  out << "usage: macdec <command> [options]   (macdec <command> --help for its options)\n\ncommands:\n";
  for (const auto& c : experiments::cli::commands()) {
    std::string name = c.name;
    name.resize(14, ' ');
    out << "  " << name << c.summary << "\n";
  }
}

// Every message on one line and of bounded length, whatever text an input put in it.
std::string shown(const std::exception& e) { return engine::one_line(e.what(), 8192); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "macdec " << MACDEC_VERSION << "\n";
    return 0;
  }
  // SIGINT and SIGTERM remove this process's temporaries before it ends.
  engine::install_temp_file_signal_handlers();
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : experiments::cli::commands()) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const experiments::cli::UsageError& e) {
      std::cerr << "macdec " << name << ": " << shown(e) << " (see macdec " << name << " --help)\n";
      return 2;
    } catch (const engine::InputError& e) {
      // A bad input file: "file[:line]: path: expected ..., got ..." (docs/input.md).
      std::cerr << "macdec " << name << ": error: " << shown(e) << "\n";
      return 1;
    } catch (const std::bad_alloc&) {
      // Sizes are checked before work starts (docs/safety.md); this is what slips through.
      std::cerr << "macdec " << name << ": error: out of memory: the inputs or sizes asked for more memory than "
                << "this machine could give (see the limits in docs/safety.md)\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "macdec " << name << ": error: " << shown(e) << "\n";
      return 1;
    }
  }
  std::cerr << "macdec: unknown command '" << name << "' (see macdec --help)\n";
  return 2;
}
