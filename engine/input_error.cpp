#include "engine/input_error.hpp"

namespace engine {

namespace {

std::string error_text(const std::string& file, const std::string& path, const std::string& message, std::size_t line) {
  // One line of bounded length, whatever the input held (a key of a megabyte, a newline in a
  // file name). Built with append: GCC 12 warns falsely (-Wrestrict, its bug 105329) on
  // "literal" + std::string here.
  std::string s = one_line(file, 4096);  // a whole path (PATH_MAX)
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!path.empty()) s.append(one_line(path, kMaxMessagePart)).append(": ");
  return s.append(one_line(message, 2 * kMaxMessagePart));
}

}  // namespace

std::string one_line(std::string_view text, std::size_t max_length) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7f) (out += "\\x") += {hex[c >> 4], hex[c & 15]};
    else out += ch;
    if (out.size() > max_length) break;
  }
  if (out.size() > max_length) {
    out.resize(max_length > 3 ? max_length - 3 : 0);
    // Not in the middle of a UTF-8 sequence.
    while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xC0) == 0x80) out.pop_back();
    if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xC0) out.pop_back();
    out += "...";
  }
  return out;
}

InputError::InputError(std::string file, std::string path, std::string message, std::size_t line)
    : std::runtime_error(error_text(file, path, message, line)),
      file_(std::move(file)),
      path_(std::move(path)),
      message_(std::move(message)),
      line_(line) {}

}  // namespace engine
