#pragma once
// Runs another program without a shell: an argument vector (argv[0] is looked up in PATH),
// a working directory, and optional files for its standard output and error. No string is
// ever interpreted by a shell, so paths with $(...), backticks, quotes or newlines are just
// names.
// What it implements is defined in docs/safety.md ("No shell, and no command through figure text").
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace engine {

struct ChildProcess {
  std::vector<std::string> argv;               // argv[0]: program name or path
  std::filesystem::path working_directory;     // empty: the current one
  std::optional<std::filesystem::path> stdout_file, stderr_file;  // empty: inherited
  bool null_stdin = true;                      // standard input from /dev/null
  double timeout_seconds = 0;                  // > 0: killed (SIGKILL) when still running after it
};

struct ChildResult {
  bool started = false;  // false: fork or exec failed (error says why)
  int exit_code = -1;    // the exit status when it exited normally
  int signal = 0;        // the signal that ended it, if any
  std::string error;
  bool timed_out = false;  // killed at timeout_seconds
  bool ok() const { return started && signal == 0 && exit_code == 0; }
};

// Runs the program to its end. Never throws for a failing child; throws std::invalid_argument
// for an empty argv.
ChildResult run_child(const ChildProcess& child);

}  // namespace engine
