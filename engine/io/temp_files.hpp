#pragma once
// Temporary files of this process that must not outlive it. A writer registers each temporary
// while it exists; on SIGINT, SIGTERM or SIGHUP a handler unlinks every registered temporary
// and re-raises the signal with its default action, so an interrupted run leaves no
// `*.tmp.*` files behind. Errors remove their temporaries themselves (the writers do).
// What it implements is defined in docs/safety.md ("What the program writes": temporaries removed
// on every exit the program controls).
#include <cstddef>
#include <filesystem>
#include <string>

namespace engine {

// The name of a temporary beside `target`: <target>.tmp.<pid>.<tag>, with the target's file name
// cut (to kMaxFileName bytes in all) when the suffix would make it longer than a file system
// allows, so that any target name that is itself legal has a temporary.
inline constexpr std::size_t kMaxFileName = 255;  // NAME_MAX of Linux file systems
std::filesystem::path temporary_path(const std::filesystem::path& target, const std::string& tag);

// Registers `path` (installing the signal handlers on first use); returns a slot for
// unregister_temp_file, or -1 when the table is full (the file is then only removed by its
// writer).
int register_temp_file(const std::filesystem::path& path);
void unregister_temp_file(int slot);

// Installs the SIGINT/SIGTERM/SIGHUP handlers now (register_temp_file does it on first use;
// the program calls it at start so that a later handler of a library cannot be missed).
void install_temp_file_signal_handlers();

// Unlinks every registered temporary now (what the signal handler does). For tests.
void remove_registered_temp_files();
// How many temporaries are registered. For tests.
int registered_temp_file_count();

}  // namespace engine
