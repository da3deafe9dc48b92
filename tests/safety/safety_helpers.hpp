#pragma once
// Helpers of the safety tests: run the built program from an argument vector (no shell),
// scratch folders, tiny files.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "engine/io/child_process.hpp"

namespace safety {

namespace fs = std::filesystem;

struct Run {
  int code = -1;
  std::string out, err;
  bool timed_out = false;  // killed at the timeout: a hang
  int signal = 0;          // what ended it, if a signal did (SIGABRT: an abort)
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline fs::path scratch_root() { return fs::temp_directory_path() / ("macdec_safety_" + std::to_string(::getpid())); }

// Removes this process's scratch folders when the test program ends (forked children _exit).
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(scratch_root(), ec);
  }
};
inline ScratchCleanup scratch_cleanup;

// A fresh scratch folder per test.
inline fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("macdec_safety_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs `macdec args...` in `cwd` (default: the source folder), killed after `timeout` seconds
// (no test may hang).
inline Run macdec(const std::vector<std::string>& args, const fs::path& cwd = MACDEC_SOURCE_DIR, double timeout = 300) {
  static int counter = 0;
  const fs::path logs = fs::temp_directory_path() / ("macdec_safety_" + std::to_string(::getpid()));
  fs::create_directories(logs);
  const fs::path out = logs / ("out" + std::to_string(counter) + ".txt"),
                 err = logs / ("err" + std::to_string(counter++) + ".txt");
  engine::ChildProcess p;
  p.argv.push_back(MACDEC_BINARY);
  p.argv.insert(p.argv.end(), args.begin(), args.end());
  p.working_directory = cwd;
  p.stdout_file = out;
  p.stderr_file = err;
  p.timeout_seconds = timeout;
  const engine::ChildResult r = engine::run_child(p);
  Run run;
  run.code = r.started && r.signal == 0 ? r.exit_code : -1;
  run.timed_out = r.timed_out;
  run.signal = r.signal;
  run.out = slurp(out);
  run.err = slurp(err);
  return run;
}

inline std::string sar() { return std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar.json"; }

inline nlohmann::json sar_json() { return nlohmann::json::parse(slurp(sar())); }

inline void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A small dataset of the SAR scenario (collected once per test program).
inline fs::path small_dataset() {
  static fs::path path;
  if (path.empty()) {
    path = scratch("dataset") / "d.jsonl";
    macdec({"collect", "-K", "4", "--threads", "1", "--out", path.string()});
  }
  return path;
}

// The tiniest sweep: one cell, one repetition, few episodes.
inline nlohmann::json tiny_sweep(const fs::path& out, const std::string& scenario = sar()) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "name": "micro",
    "grid": {"rho": [0.85], "K": [6], "M": [2], "Q": [1]},
    "algorithms": ["poem"], "repetitions": 1, "seed": 3,
    "poem": {"max_iterations": 5},
    "isem": {"epsilon": 0.05, "t_max": 1},
    "evaluation": {"eval_min": 4, "test_episodes": 4, "onpolicy_episodes": 4, "reference_episodes": 4},
    "figures": [{"name": "k", "x": "K"}]
  })");
  j["scenario"] = scenario;
  j["output_dir"] = out.string();
  return j;
}

}  // namespace safety
