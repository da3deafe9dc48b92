#include "experiments/scenario_files.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "engine/json_input.hpp"

namespace experiments {

namespace fs = std::filesystem;

namespace {

const std::string kPrefix = "configs/scenarios/";

// A bare name, or a path under configs/scenarios/: a built-in scenario's file name; else "".
std::string builtin_file(const std::string& arg) {
  const bool bare = arg.find('/') == std::string::npos;
  const bool under_configs = arg.rfind(kPrefix, 0) == 0 || arg.rfind("./" + kPrefix, 0) == 0;
  if (!bare && !under_configs) return {};
  return bare ? (fs::path(arg).extension() == ".json" ? arg : arg + ".json") : fs::path(arg).filename().string();
}

// The installed places of a built-in scenario's file.
std::vector<fs::path> installed_places(const std::string& file) {
  std::vector<fs::path> places;
  std::error_code ec;
  if (const char* dir = std::getenv("MACDEC_SCENARIO_DIR"); dir && *dir) places.push_back(fs::path(dir) / file);
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) places.push_back(exe.parent_path().parent_path() / "share" / "macdec" / "scenarios" / file);
#ifdef MACDEC_SHARE_DIR
  places.push_back(fs::path(MACDEC_SHARE_DIR) / "scenarios" / file);
#endif
  return places;
}

}  // namespace

std::string resolve_scenario_path(const std::string& arg) {
  std::error_code ec;
  if (arg.empty()) throw std::runtime_error("--scenario needs a file or a scenario name");
  if (fs::exists(arg, ec)) return arg;
  const std::string file = builtin_file(arg);
  if (file.empty()) throw std::runtime_error(arg + ": no such scenario file");
  std::vector<fs::path> places;
  if (arg.find('/') == std::string::npos) places.push_back(fs::path(kPrefix) / file);
  for (const fs::path& p : installed_places(file)) places.push_back(p);
  std::string looked = "'" + arg + "'";
  for (const auto& p : places) {
    if (fs::is_regular_file(p, ec)) return p.string();
    looked += ", " + p.lexically_normal().string();
  }
  throw std::runtime_error("scenario '" + arg + "' not found; looked in " + looked +
                           " (run from the source folder, or install with cmake --install)");
}

std::string resolve_config_path(const std::string& config_file, const std::string& field, const std::string& value,
                                bool scenario) {
  std::error_code ec;
  const fs::path written(value);
  std::vector<fs::path> places;
  if (written.is_absolute()) {
    places.push_back(written);
  } else {
    const fs::path config = fs::absolute(fs::path(config_file), ec);
    for (fs::path dir = config.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      places.push_back((dir / written).lexically_normal());
      if (dir == dir.parent_path()) break;
    }
    if (scenario)
      if (const std::string file = builtin_file(value); !file.empty())
        for (const fs::path& p : installed_places(file)) places.push_back(p.lexically_normal());
  }
  std::string looked;
  for (const fs::path& p : places) {
    if (fs::is_regular_file(p, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  engine::JsonSource{config_file}.fail(
      field, std::string(scenario ? "expected a scenario file (or a built-in scenario name)" : "expected a file") +
                 ", relative to the config file's folder or a folder above it, got \"" + value +
                 "\": not found; looked in " + looked);
}

}  // namespace experiments
