#pragma once
// Writes a whole file or nothing: the content goes to a temporary name of this process and
// call of its own beside the target, which is renamed over the target once complete. Readers
// (and a run that was killed midway) never see half a file, and concurrent writers of the same
// target (threads, shards, MPI ranks) never write into each other's temporary.
//
// Only a regular file (or nothing) is ever replaced (engine/io/output_path.hpp): "-" and
// /dev/stdout go to standard output, an existing character device is written through, a FIFO,
// directory or other special file is refused, and so is a path that is or leads to a protected
// input (engine::protect_input). Temporaries are registered with
// engine/io/temp_files.hpp, so SIGINT and SIGTERM remove them too.
// What it implements is defined in docs/safety.md ("What the program writes") and
// docs/experiments.md ("What a sweep writes").
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

// Creates missing parent folders. Throws std::runtime_error (OutputError for a refused path)
// naming the path on failure, after removing the temporary.
// With through_symlink false (the files of an output folder), a path that is a symbolic link is
// refused instead of written through.
void write_file_atomically(const std::filesystem::path& path, std::string_view content, bool through_symlink = true);

// Several outputs of one command that appear all together or not at all: commit() writes every
// content to its temporary first and renames them only when all were written. A failure (or
// destruction without commit) removes every temporary and leaves the targets as they were.
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();
  void add(const std::filesystem::path& path, std::string content);
  void commit();

 private:
  struct Pending {
    std::filesystem::path path;
    std::string content;
  };
  std::vector<Pending> pending_;
};

}  // namespace engine
