#pragma once
// Writes a whole file or nothing: the content goes to a temporary name of this process and
// call of its own beside the target, which is renamed over the target once complete. Readers
// (and a run that was killed midway) never see half a file, and concurrent writers of the same
// target (threads, shards, MPI ranks) never write into each other's temporary.
#include <filesystem>
#include <string_view>

namespace engine {

// Creates missing parent folders. Throws std::runtime_error naming the path on failure, after
// removing the temporary.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace engine
