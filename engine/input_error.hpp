#pragma once
// The one error type of bad input (docs/input.md): a file that cannot be read, is not valid, or
// holds a value out of place. Its own header, so that the file readers (text_file) and the JSON
// reader (json_input) both throw it without including each other.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace engine {

// Bad input: a file that cannot be read, is not valid, or holds a value out of place.
// what() is "file[:line]: [path: ]message".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string path, std::string message, std::size_t line = 0);
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // "" for the file as a whole
  const std::string& message() const { return message_; }
  std::size_t line() const { return line_; }  // 1-based; 0 when not known

 private:
  std::string file_, path_, message_;
  std::size_t line_;
};

// `text` on one line and at most `max_length` bytes: newlines, tabs and other control characters
// are shown escaped (\n, \t, \x1b), a longer text is cut and ends in "...". Every message of
// the program passes through it (InputError's parts, and main's catch).
std::string one_line(std::string_view text, std::size_t max_length);
// The longest field path an InputError shows (its message: twice that, its file: 4096 bytes).
inline constexpr std::size_t kMaxMessagePart = 400;

}  // namespace engine
