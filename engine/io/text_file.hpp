#pragma once
// Reading input files with errors that say what is wrong: "is a directory", "cannot open file
// (No such file or directory)". JSON is read by engine/json_input.hpp.
// What it implements is defined in docs/input.md and docs/safety.md ("Inputs cannot exhaust time or
// memory").
#include <cstddef>
#include <filesystem>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace engine {

// Why `path` cannot be read as a file ("is a directory, not a file", "cannot open file (...)"),
// or an empty string when it can.
std::string input_file_problem(const std::filesystem::path& path);

// The whole file; throws engine::InputError "<path>: <problem>".
std::string read_text_file(const std::filesystem::path& path);

// The longest line (JSON Lines record) a reader accepts: a line is refused as soon as it is
// longer, before it is parsed (an episode of the largest scenario is well under 1 MiB).
inline constexpr std::size_t kMaxRecordBytes = 16u << 20;  // 16 MiB

enum class LineRead { line, unterminated, end, too_long };
// Reads one '\n'-terminated line into `line` (without the '\n'), reading at most max_bytes + 1
// characters of it: `line` (a complete line), `unterminated` (the last line has no '\n'),
// `end` (nothing left) or `too_long` (the line exceeds max_bytes; the rest is not read).
LineRead read_line(std::istream& in, std::string& line, std::size_t max_bytes = kMaxRecordBytes);

}  // namespace engine
