#include "engine/io/text_file.hpp"

#include "engine/input_error.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/stat.h>

namespace engine {

namespace fs = std::filesystem;

std::string input_file_problem(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::string("cannot open file (") + std::strerror(errno) + ")";
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string("cannot open file (") + std::strerror(errno) + ")";
  return {};
}

std::string read_text_file(const fs::path& path) {
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw InputError(path.string(), "", problem);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "", "read error");
  return text.str();
}

LineRead read_line(std::istream& in, std::string& line, std::size_t max_bytes) {
  line.clear();
  std::streambuf* buffer = in.rdbuf();
  if (!buffer) return LineRead::end;
  for (;;) {
    const auto c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) return line.empty() ? LineRead::end : LineRead::unterminated;
    if (c == '\n') return LineRead::line;
    if (line.size() >= max_bytes) return LineRead::too_long;
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace engine
