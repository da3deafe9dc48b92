#include "experiments/sweep/output_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/io/atomic_file.hpp"
#include "engine/io/output_path.hpp"
#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"
#include "experiments/sweep/records.hpp"
#include "learning/learner_registry.hpp"
#include "learning/memory_estimate.hpp"
#include "models/simulator.hpp"

namespace experiments {

namespace fs = std::filesystem;
using nlohmann::json;

FolderLock::FolderLock(const fs::path& lock_file, bool shared) {
  // Never through a link (the pid written below would truncate its target), never a FIFO.
  fd_ = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd_ < 0) throw std::runtime_error(lock_file.string() + ": cannot open the lock file (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(lock_file.string() + ": is not a regular file; cannot use it as the lock file");
  }
  if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw std::runtime_error(lock_file.parent_path().string() +
                               ": another sweep is writing this folder right now (it holds " + lock_file.string() +
                               "); wait for it to finish, or use another output_dir");
    throw std::runtime_error(lock_file.string() + ": cannot lock (" + std::strerror(e) + ")");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (!shared && ::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::write(fd_, pid.data(), pid.size());
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

json experiment_identity(const SweepConfig& config, const std::string& scenario_hash) {
  json c = config.source;
  if (c.is_object()) {
    c.erase("output_dir");
    c.erase("scenario");
  }
  return {{"config", c}, {"scenario_hash", scenario_hash}, {"program_version", MACDEC_VERSION}};
}

namespace {

std::string first_difference(const json& a, const json& b, const std::string& path = "") {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return p;
      const std::string d = first_difference(*it, b.at(it.key()), p);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    return {};
  }
  return a == b ? std::string() : (path.empty() ? std::string("(top level)") : path);
}

// The sections some learner reads (learning/learner.hpp): they change only that learner's cells.
std::vector<std::string> learner_sections() {
  std::vector<std::string> out;
  for (const learning::Learner* l : learning::learners())
    for (const auto& s : l->sections())
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  return out;
}

json stored_identity(const fs::path& other) {
  const fs::path stored = other / "experiment.json";
  if (!fs::is_regular_file(stored))
    throw engine::InputError(other.string(), "", "--reuse-from: not a sweep's output folder (no experiment.json)");
  return engine::read_json_file(stored);
}

void require_same_experiment(const SweepConfig& config, const std::string& scenario_hash, const fs::path& other,
                             const json& stored) {
  // What does not change a cell's record: a cell's data and seeds depend on (rho, repetition),
  // its learning and evaluation on the settings kept here and on its own learner's sections
  // (compared per record by reusable_records).
  auto computation = [](json identity) {
    if (identity.contains("config") && identity["config"].is_object()) {
      for (const char* key : {"name", "description", "grid", "algorithms", "figures"}) identity["config"].erase(key);
      for (const auto& section : learner_sections()) identity["config"].erase(section);
    }
    return identity;
  };
  const json theirs = computation(stored);
  const json ours = computation(experiment_identity(config, scenario_hash));
  if (theirs != ours)
    throw engine::InputError((other / "experiment.json").string(), first_difference(theirs, ours),
                             "--reuse-from: its records are of another experiment (this field differs)");
}

// Whether the two configs give `learner` the same sections (absent and {} are the same: defaults).
bool same_sections(const learning::Learner& learner, const json& ours, const json& theirs) {
  for (const auto& section : learner.sections()) {
    const json empty = json::object();
    const json& a = ours.contains(section) ? ours.at(section) : empty;
    const json& b = theirs.contains(section) ? theirs.at(section) : empty;
    if (a != b) return false;
  }
  return true;
}

}  // namespace

std::map<CellKey, CellRecord> reusable_records(const SweepConfig& config, const std::string& scenario_hash,
                                               const fs::path& other) {
  const json stored = stored_identity(other);
  require_same_experiment(config, scenario_hash, other, stored);
  std::map<CellKey, CellRecord> records = read_record_file((other / "records.jsonl").string());
  // Only the cells whose learner was given the same fields.
  const json& theirs = stored.contains("config") ? stored.at("config") : json::object();
  for (auto it = records.begin(); it != records.end();)
    it = same_sections(learner_of(it->first.algorithm), config.source, theirs) ? std::next(it) : records.erase(it);
  return records;
}

std::vector<ReferenceRow> reusable_references(const SweepConfig& config, const std::string& scenario_hash,
                                              const fs::path& other) {
  require_same_experiment(config, scenario_hash, other, stored_identity(other));
  const fs::path file = other / "references.json";
  if (!fs::exists(file)) return {};
  return read_references_file(file.string());
}

void check_folder_files(const fs::path& dir) {
  std::error_code ec;
  // (The folder itself, or its cache/, may be a link to a folder elsewhere: its files are
  // what is written.)
  for (const fs::path& d : {dir, dir / "cache"}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& entry : fs::directory_iterator(d, ec)) {
      const fs::path p = entry.path();
      const auto st = fs::symlink_status(p, ec);
      if (fs::is_directory(st)) continue;
      engine::refuse_symlink(p);  // a link, a FIFO, a socket, a device
      if (const std::string m = engine::protected_input_of(p); !m.empty())
        throw engine::OutputError(m + " (it lies in the output folder " + dir.string() + ")");
    }
  }
}

void claim_output_folder(const SweepConfig& config, const std::string& scenario_hash) {
  const fs::path dir(config.output_dir);
  const fs::path stored_config = dir / "config.json", stored_experiment = dir / "experiment.json";
  const json now = experiment_identity(config, scenario_hash);
  check_folder_files(dir);
  // Records without experiment.json could be of any scenario: nothing to check a resume against.
  if (!fs::exists(stored_experiment) && fs::is_directory(dir)) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("records", 0) == 0 && entry.path().extension() == ".jsonl" && fs::file_size(entry.path(), ec) > 0)
        throw engine::InputError(config.file, "output_dir",
                                 "the output folder " + config.output_dir + " holds records (" + name +
                                     ") but no experiment.json, so the scenario they were computed on cannot be "
                                     "checked; use another output_dir or remove the folder");
    }
  }
  if (fs::exists(stored_experiment)) {
    const json before = engine::read_json_file(stored_experiment);
    if (before != now) {
      const std::string what = first_difference(before, now);
      std::string why = "a different config (" + what + " differs)";
      if (what == "scenario_hash") why = "another scenario: the scenario file changed since it ran (content hash " +
                                         before.value("scenario_hash", std::string("?")) + ", now " + scenario_hash + ")";
      if (what == "program_version") why = "another program version (" +
                                            before.value("program_version", std::string("?")) + ", this is " +
                                            MACDEC_VERSION + ")";
      throw engine::InputError(config.file, "output_dir",
                               "the output folder " + config.output_dir + " holds the results of " + why + " (" +
                                   stored_experiment.string() + "); use another output_dir or remove the folder");
    }
  } else if (fs::exists(stored_config)) {
    // A folder of an older version: compare the config without its paths.
    json before = engine::read_json_file(stored_config);
    if (before.is_object()) {
      before.erase("output_dir");
      before.erase("scenario");
    }
    if (before != now.at("config"))
      throw engine::InputError(config.file, "output_dir",
                               "the output folder " + config.output_dir + " holds the results of a different config (" +
                                   stored_config.string() + ": " + first_difference(before, now.at("config")) +
                                   " differs); use another output_dir or remove the folder");
  }
  // Everything is serialized before the folder is made: an error leaves no folder behind.
  const std::string config_text = config.source.dump(2) + "\n", experiment_text = now.dump(2) + "\n";
  const bool existed = fs::exists(dir);
  fs::create_directories(dir);
  try {
    write_file_atomically(stored_config.string(), config_text);
    write_file_atomically(stored_experiment.string(), experiment_text);
    write_file_atomically((dir / "version.json").string(),
                          json{{"program", "macdec"}, {"version", MACDEC_VERSION}}.dump(2) + "\n");
  } catch (...) {
    std::error_code ec;
    if (!existed) fs::remove_all(dir, ec);
    throw;
  }
}

std::size_t remove_stale_temporaries(const fs::path& dir) {
  std::size_t removed = 0;
  for (const fs::path& d : {dir, dir / "cache"}) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& entry : fs::directory_iterator(d, ec)) {
      const std::string name = entry.path().filename().string();
      const auto at = name.rfind(".tmp.");
      if (at == std::string::npos || !entry.is_regular_file(ec)) continue;
      // <target>.tmp.<pid>.<n>
      const std::string rest = name.substr(at + 5);
      const auto dot = rest.find('.');
      if (dot == std::string::npos || dot == 0) continue;
      const std::string pid_text = rest.substr(0, dot);
      if (pid_text.find_first_not_of("0123456789") != std::string::npos || pid_text.size() > 9) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
      const bool alive = pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
      if (alive) continue;  // a running writer's (or our own)
      if (fs::remove(entry.path(), ec)) ++removed;
    }
  }
  return removed;
}

void check_records_file(const std::string& file, const std::vector<CellKey>& cells) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return;
  const std::set<CellKey> grid(cells.begin(), cells.end());
  std::string line;
  engine::JsonSource source{file};
  for (engine::LineRead got; (got = engine::read_line(in, line)) != engine::LineRead::end;) {
    ++source.line;
    if (got == engine::LineRead::unterminated) break;  // partial last line: dropped on load
    if (got == engine::LineRead::too_long)
      source.fail("", "a record longer than " + std::to_string(engine::kMaxRecordBytes >> 20) +
                          " MiB (the limit of a record line); refusing to parse it");
    const CellRecord r = record_from_json(engine::parse_json_text(line, file, source.line), source);
    if (!grid.count(r.key))
      source.fail("", "the record of " + to_string(r.key) + " is not a cell of this sweep's grid");
  }
}

void check_sweep_memory(const SweepConfig& config, const models::Scenario& scenario) {
  std::vector<learning::AgentSpec> agents;
  const models::Simulator probe(scenario);
  for (int r = 0; r < probe.robot_count(); ++r)
    agents.push_back({probe.type_name(r), probe.observation_count(r), probe.macro_action_count(r)});
  int q = 1, m = 1;
  for (int x : config.grid.Q) q = std::max(q, x);
  for (int x : config.grid.M) m = std::max(m, x);
  try {
    learning::check_learning_memory(agents, q, m, 8, "grid.Q", "grid.M");
  } catch (const std::invalid_argument& e) {
    throw engine::InputError(config.file, "", e.what());
  }
}


}  // namespace experiments
