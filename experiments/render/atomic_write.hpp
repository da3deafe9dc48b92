#pragma once
// Writes a whole output file or nothing: the content goes to a temporary name next to the
// target (`<path>.tmp.<pid>`), which is renamed over the target once complete; on any error
// the temporary is removed and std::runtime_error (one line, naming the path) is thrown.
#include <string>
#include <string_view>

namespace experiments::render {

void write_file_atomically(const std::string& path, std::string_view content);

}  // namespace experiments::render
