#include "experiments/sweep/records.hpp"

#include "engine/io/atomic_file.hpp"
#include "engine/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace experiments {

namespace fs = std::filesystem;

namespace {

// Undefined values are written as null and read back as NaN (never as a number they are not).
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
nlohmann::json finite_or_null(const std::vector<double>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (double x : v) out.push_back(finite_or_null(x));
  return out;
}

}  // namespace

nlohmann::json to_json(const CellRecord& r, bool with_timings) {
  const auto& m = r.metrics;
  nlohmann::json j{
      {"algorithm", algorithm_name(r.key.algorithm)},
      {"rho", r.key.rho},
      {"K", r.key.K},
      {"M", r.key.M},
      {"Q", r.key.Q},
      {"repetition", r.key.repetition},
      {"test_value", m.test_value},
      {"test_ess", m.test_ess},
      // -inf or NaN: iSEM's selection score was undefined on D_eval (e.g. WPDIS with every weight 0).
      {"eval_value", finite_or_null(m.eval_value)},
      {"onpolicy_value", m.onpolicy_value},
      {"onpolicy_se", m.onpolicy_se},
      {"victims_saved", m.victims_saved},
      {"victims_lost", m.victims_lost},
      {"poem_iterations", m.poem_iterations},
      {"poem_runs", m.poem_runs},
      {"isem_restarts", m.isem_restarts},
      {"isem_iterations", m.isem_iterations},
      {"best_eval_per_iteration", finite_or_null(m.best_eval_per_iteration)},
  };
  // The extra grid axes of the cell (grid_axes.hpp); absent without them.
  if (!r.key.axes.empty()) j["axes"] = axes_json(r.key.axes);
  if (!m.estimates.empty()) {
    nlohmann::json e = nlohmann::json::object();
    for (const auto& [name, x] : m.estimates)
      e[name] = {{"value", std::isfinite(x.value) ? nlohmann::json(x.value) : nlohmann::json(nullptr)},
                 {"log_abs_value", std::isfinite(x.log_abs_value) ? nlohmann::json(x.log_abs_value) : nlohmann::json(nullptr)},
                 {"sign", x.sign},
                 {"ess", x.ess},
                 {"max_share", x.max_share}};
    j["estimates"] = std::move(e);
  }
  if (learner_of(r.key.algorithm).needs_simulator()) {
    j["simulated_episodes"] = m.simulated_episodes;
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& p : m.curve) curve.push_back({p.simulated_episodes, finite_or_null(p.value)});
    j["curve"] = std::move(curve);
  }
  if (with_timings) {
    j["collect_seconds"] = m.collect_seconds;
    j["learn_seconds"] = m.learn_seconds;
    j["evaluate_seconds"] = m.evaluate_seconds;
  }
  return j;
}

CellRecord record_from_json(const nlohmann::json& j, const engine::JsonSource& source) {
  const engine::JsonObject o(j, source);
  CellRecord r;
  const std::string algo = o.string("algorithm");
  const auto algorithm = parse_algorithm(algo);
  if (!algorithm) o.fail("algorithm", "expected an algorithm name, got \"" + algo + "\"");
  r.key.algorithm = *algorithm;
  // Counts: non-negative integers (never "K": 10.5).
  auto count = [&](const char* key) { return static_cast<int>(o.integer(key, 0, 1'000'000'000)); };
  // Undefined values were written as null: NaN (or `if_null`).
  auto number_or_null = [](const engine::JsonObject& x, const char* key, double if_null) {
    return x.value(key).is_null() ? if_null : x.number(key);
  };
  r.key.rho = o.number("rho");
  r.key.K = count("K");
  r.key.M = count("M");
  r.key.Q = count("Q");
  r.key.repetition = count("repetition");
  if (o.has("axes")) {
    const engine::JsonObject axes = o.object("axes");
    for (const std::string& name : axes.keys()) {
      if (axis_section(name).empty()) axes.fail(name, "expected an axis name SECTION.FIELD");
      r.key.axes.push_back({name, axes.number(name)});
    }
    std::sort(r.key.axes.begin(), r.key.axes.end());
    axes.finish();
  }
  auto& m = r.metrics;
  m.test_value = o.number("test_value");
  m.test_ess = o.number("test_ess");
  m.eval_value = number_or_null(o, "eval_value", std::nan(""));
  m.onpolicy_value = o.number("onpolicy_value");
  m.onpolicy_se = o.number("onpolicy_se");
  m.victims_saved = o.number("victims_saved");
  m.victims_lost = o.number("victims_lost");
  m.poem_iterations = count("poem_iterations");
  m.poem_runs = count("poem_runs");
  m.isem_restarts = count("isem_restarts");
  m.isem_iterations = count("isem_iterations");
  const engine::JsonArray best = o.array("best_eval_per_iteration");
  for (std::size_t i = 0; i < best.size(); ++i)
    m.best_eval_per_iteration.push_back(best.value(i).is_null() ? std::nan("") : best.number(i));
  if (o.has("estimates")) {
    const engine::JsonObject estimates = o.object("estimates");
    for (const std::string& name : estimates.keys()) {
      const engine::JsonObject x = estimates.object(name);
      // null: undefined (NaN) value, or a log magnitude of -inf (the value 0).
      m.estimates[name] = {number_or_null(x, "value", std::nan("")), number_or_null(x, "log_abs_value", -INFINITY),
                           static_cast<int>(x.integer("sign", -1, 1)), x.number("ess"), x.number("max_share")};
      x.finish();
    }
  }
  if (o.has("simulated_episodes")) m.simulated_episodes = o.unsigned_integer("simulated_episodes");
  if (o.has("curve")) {
    const engine::JsonArray curve = o.array("curve");
    for (std::size_t i = 0; i < curve.size(); ++i) {
      const engine::JsonArray point = curve.array(i, 2, 2);
      const std::int64_t episodes = point.integer(0, 0, std::int64_t{1} << 53);
      m.curve.push_back({static_cast<std::uint64_t>(episodes), point.value(1).is_null() ? std::nan("") : point.number(1)});
    }
  }
  m.collect_seconds = o.number_or("collect_seconds", 0.0);
  m.learn_seconds = o.number_or("learn_seconds", 0.0);
  m.evaluate_seconds = o.number_or("evaluate_seconds", 0.0);
  o.finish();
  return r;
}

double estimate_of(const CellMetrics& m, const std::string& estimator) {
  const auto it = m.estimates.find(estimator);
  return it == m.estimates.end() ? std::nan("") : it->second.value;
}

const std::vector<MetricInfo>& summary_metrics() {
  static const std::vector<MetricInfo> metrics{
      {"test_value", [](const CellMetrics& m) { return m.test_value; }},
      {"test_wis", [](const CellMetrics& m) { return estimate_of(m, "wis"); }},
      {"test_wpdis", [](const CellMetrics& m) { return estimate_of(m, "wpdis"); }},
      {"test_clipped", [](const CellMetrics& m) { return estimate_of(m, "clipped"); }},
      {"onpolicy_value", [](const CellMetrics& m) { return m.onpolicy_value; }},
      {"victims_saved", [](const CellMetrics& m) { return m.victims_saved; }},
      {"victims_lost", [](const CellMetrics& m) { return m.victims_lost; }},
      {"test_ess", [](const CellMetrics& m) { return m.test_ess; }},
      {"eval_value", [](const CellMetrics& m) { return m.eval_value; }},
      {"run_time_s", [](const CellMetrics& m) { return m.collect_seconds + m.learn_seconds + m.evaluate_seconds; }},
      {"learn_time_s", [](const CellMetrics& m) { return m.learn_seconds; }},
      {"poem_iterations", [](const CellMetrics& m) { return static_cast<double>(m.poem_iterations); }},
      {"isem_restarts", [](const CellMetrics& m) { return static_cast<double>(m.isem_restarts); }},
      {"simulated_episodes", [](const CellMetrics& m) { return static_cast<double>(m.simulated_episodes); }},
  };
  return metrics;
}

RecordStore::RecordStore(std::string path) : path_(std::move(path)) {}

namespace {

// Parses the complete lines of `text` into `out`; returns the end of the last complete line.
std::size_t parse_records(const std::string& path, const std::string& text, std::map<CellKey, CellRecord>& out) {
  std::size_t pos = 0, line_no = 0, good_end = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    ++line_no;
    if (nl == std::string::npos) break;  // partial last line: the writer died mid-line
    const engine::JsonSource source{path, line_no};
    const CellRecord r =
        record_from_json(engine::parse_json_text(std::string_view(text).substr(pos, nl - pos), path, line_no), source);
    out[r.key] = r;
    pos = nl + 1;
    good_end = pos;
  }
  return good_end;
}

std::string read_whole(const std::string& path, bool& exists) {
  std::ifstream in(path, std::ios::binary);
  exists = static_cast<bool>(in);
  if (!exists) return {};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace

void RecordStore::load() {
  records_.clear();
  bool exists = false;
  const std::string text = read_whole(path_, exists);
  if (!exists) return;  // no records yet
  const std::size_t good_end = parse_records(path_, text, records_);
  if (good_end < text.size()) fs::resize_file(path_, good_end);
}

std::map<CellKey, CellRecord> read_record_file(const std::string& path) {
  std::map<CellKey, CellRecord> out;
  bool exists = false;
  const std::string text = read_whole(path, exists);
  if (exists) parse_records(path, text, out);
  return out;
}

void RecordStore::append(const CellRecord& record) {
  const std::string line = to_json(record).dump() + "\n";
  // Never through a link, never into a FIFO (no wait: O_NONBLOCK), only into a regular file.
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path_ + ": cannot open for appending (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw std::runtime_error(path_ + ": is not a regular file; refusing to append records to it");
  }
  const ssize_t n = ::write(fd, line.data(), line.size());
  const bool ok = n == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error(path_ + ": write failed");
  records_[record.key] = record;
}

void RecordStore::rewrite_sorted() const {
  std::string text;
  for (const auto& [key, r] : records_) text += to_json(r).dump() + "\n";
  write_file_atomically(path_, text);
}

void write_file_atomically(const std::string& path, const std::string& text) {
  engine::write_file_atomically(path, text, /*through_symlink=*/false);  // a folder's files are its own
}

}  // namespace experiments
