#pragma once
// What a command may write, checked before it does any work. A result is written to a
// temporary beside its path and renamed over it, but only when the path is absent or a regular
// file (a symlink to a regular file: its target is replaced, the link stays). "-" and
// /dev/stdout mean standard output; an existing character device (e.g. /dev/null, a terminal)
// is written through as a stream, opened without blocking. A FIFO, socket, directory, block
// device or anything else that exists and is not a regular file is refused: it is never
// replaced, and a FIFO is never opened (opening one blocks until a reader comes).
// A result is never one of the files the command reads (protect_input), nor leads to one.
// What it implements is defined in docs/safety.md ("What the program writes", "No input is ever
// overwritten", "No output can hang").
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

// An output (or an input/output pair) that cannot be used. The message names the path and,
// when known, the option.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class OutputKind {
  file,             // created or replaced atomically (temporary + rename)
  standard_output,  // "-", /dev/stdout
  stream,           // an existing character device, written through
};

struct OutputTarget {
  std::filesystem::path path;      // as given
  std::filesystem::path resolved;  // what is written: the symlink's target for a link
  OutputKind kind = OutputKind::file;
};

// Classifies `path` without touching it; throws OutputError when it must be refused.
OutputTarget classify_output(const std::filesystem::path& path);

// classify_output, then checks that the file can be created: its folder (the nearest existing
// ancestor when folders are missing) must be a writable folder, and, when it exists, a probe
// temporary is created in it and removed again. `what` names the output in messages
// (e.g. "--log").
OutputTarget check_output(const std::filesystem::path& path, std::string_view what = {});

// Registers a file the running command reads (a scenario, config, dataset, controller, the
// files of a --reuse-from folder): from then on, classify_output (and so every write of
// engine/io/atomic_file.hpp) refuses a result whose path is it or leads to it (by device and inode,
// or by normalized path when it does not exist), naming `what` and the path. For the life of
// the process; thread-safe.
void protect_input(const std::filesystem::path& path, std::string_view what = {});
// The refusal message when `path` is a protected input, else "".
std::string protected_input_of(const std::filesystem::path& path);
// Forgets every protected input (tests that run several commands in one process).
void clear_protected_inputs();

// Refuses (OutputError) a path that exists and is a symbolic link or not a regular file: for the
// files of an output folder, which are replaced in place and never written through a link.
void refuse_symlink(const std::filesystem::path& path, std::string_view what = {});

struct NamedPath {
  std::string what;  // option or role, e.g. "--out"
  std::filesystem::path path;
};

// Checks every output (check_output) and refuses an output that is also an input, or two
// outputs that are the same file: by device and inode when both exist, by normalized absolute
// path otherwise. Streams (standard output, devices) are not compared.
void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs = {});

// True when a and b name the same file (device and inode when both exist, normalized absolute
// path otherwise).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace engine
