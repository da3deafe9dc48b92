#pragma once
// Runs the built `macdec` program as a user would, from an argument vector: never through a
// shell (docs/safety.md). The including test target defines MACDEC_BINARY.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/child_process.hpp"

namespace test_support {

// Standard output into `out`, standard error into `err`; the exit code, or -1 when the program
// could not start or died of a signal.
inline int run_macdec(const std::vector<std::string>& args, const std::filesystem::path& out,
                      const std::filesystem::path& err) {
  engine::ChildProcess p;
  p.argv = {MACDEC_BINARY};
  p.argv.insert(p.argv.end(), args.begin(), args.end());
  p.stdout_file = out;
  p.stderr_file = err;
  const engine::ChildResult r = engine::run_child(p);
  return r.started && r.signal == 0 ? r.exit_code : -1;
}

// The same with `words` split at spaces (the tests' paths hold none).
inline int run_macdec(const std::string& words, const std::filesystem::path& out, const std::filesystem::path& err) {
  std::vector<std::string> args;
  std::istringstream in(words);
  for (std::string w; in >> w;) args.push_back(w);
  return run_macdec(args, out, err);
}

// Standard output, then standard error, into one file `log`.
template <class Args>
int run_macdec_logged(const Args& args, const std::filesystem::path& log) {
  const std::filesystem::path err = log.string() + ".err";
  const int rc = run_macdec(args, log, err);
  std::ofstream(log, std::ios::app) << std::ifstream(err).rdbuf();
  return rc;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace test_support
