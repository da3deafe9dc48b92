#pragma once
// The one strict reader of input files (docs/input.md). Every reader of configs, scenarios,
// robot-type parameters, datasets, controllers, traces, records and references.json reads
// JSON through JsonObject and JsonArray, and every bad input is an InputError whose message is
//   file[:line]: path.to.field: expected ..., got ...
// (the line where one is known: JSON Lines records, JSON syntax errors, .dpomdp lines).
// Domain-free: it knows JSON, numbers, names and rectangles, nothing of robots or learning.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/input_error.hpp"

namespace engine {

// Why `text` is not valid UTF-8 ("an invalid UTF-8 byte 0xFF at index 3"), or "".
std::string utf8_problem(std::string_view text);

// Where the JSON came from. Views keep a pointer to it: it must outlive them.
struct JsonSource {
  std::string file;
  std::size_t line = 0;  // the JSON Lines line, or 0 for a whole file
  [[noreturn]] void fail(const std::string& path, const std::string& message) const;
};

// A numeric interval; open ends exclude the bound.
struct Interval {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double lo = -kInfinity, hi = kInfinity;
  bool lo_open = false, hi_open = false;
  static Interval closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Interval positive(double hi = kInfinity) { return {0.0, hi, true, false}; }
  static Interval non_negative(double hi = kInfinity) { return {0.0, hi, false, false}; }
  static Interval any() { return {}; }
  bool contains(double v) const;
  std::string describe() const;  // "(0, 10]", "[0, inf)"
};

// [x0, x1, y0, y1].
using Rect4 = std::array<double, 4>;

// The value as messages show it: its JSON text, cut at 60 characters.
std::string describe_json(const nlohmann::json& v);
// A number as messages show it (shortest round-trip form up to 15 digits).
std::string format_number(double v);
// "\"a\", \"b\", \"c\"".
std::string quoted_list(std::initializer_list<const char*> items);
// The same for a list known only at run time.
std::string quoted_list(const std::vector<std::string>& items);

class JsonArray;

// A view of one JSON object at a path within a source. Getters throw InputError naming the
// path. Unknown keys are rejected by only() (a fixed list) or by finish() (every key that no
// getter read).
class JsonObject {
 public:
  JsonObject(const nlohmann::json& value, const JsonSource& source, std::string path = {});
  JsonObject(const nlohmann::json&&, const JsonSource&, std::string = {}) = delete;
  JsonObject(const nlohmann::json&, const JsonSource&&, std::string = {}) = delete;

  bool has(std::string_view key) const;
  // The raw value; the key is required.
  const nlohmann::json& value(std::string_view key) const;

  double number(std::string_view key, const Interval& range = Interval::any()) const;
  double number_or(std::string_view key, double fallback, const Interval& range = Interval::any()) const;
  // The same in the closed interval [lo, hi].
  double number(std::string_view key, double lo, double hi) const { return number(key, Interval::closed(lo, hi)); }
  double number_or(std::string_view key, double fallback, double lo, double hi) const {
    return number_or(key, fallback, Interval::closed(lo, hi));
  }
  std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi) const;
  std::int64_t integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const;
  // Any non-negative 64-bit integer.
  std::uint64_t unsigned_integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  bool boolean_or(std::string_view key, bool fallback) const;
  std::string string(std::string_view key, std::size_t min_length = 0) const;
  std::string string_or(std::string_view key, const std::string& fallback, std::size_t min_length = 0) const;
  // A string that must be one of `allowed`.
  std::string choice(std::string_view key, std::initializer_list<const char*> allowed) const;
  // Non-empty lists.
  std::vector<double> numbers(std::string_view key, const Interval& range) const;
  std::vector<double> numbers(std::string_view key, double lo, double hi) const {
    return numbers(key, Interval::closed(lo, hi));
  }
  std::vector<std::int64_t> integers(std::string_view key, std::int64_t lo, std::int64_t hi) const;
  std::vector<std::string> choices(std::string_view key, std::initializer_list<const char*> allowed) const;
  // [x0, x1, y0, y1] with x0 < x1 and y0 < y1 (x0 <= x1, y0 <= y1 when !strict).
  Rect4 rect(std::string_view key, bool strict = true) const;
  // [x, y].
  std::array<double, 2> point(std::string_view key) const;
  JsonObject object(std::string_view key) const;
  JsonArray array(std::string_view key, std::size_t min_size = 0, std::size_t max_size = SIZE_MAX) const;

  // The keys of this object, in sorted order (for objects keyed by name).
  std::vector<std::string> keys() const;
  // Fails on the first key not in `known`.
  void only(std::initializer_list<const char*> known) const;
  // Fails on the first key that no getter read; the message lists the known keys: every key
  // a getter or has() asked for, in the order asked.
  void finish() const;

  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  // An error about this object as a whole.
  [[noreturn]] void fail_here(const std::string& message) const;
  std::string key_path(std::string_view key) const;
  const std::string& path() const { return path_; }
  const JsonSource& source() const { return *source_; }
  const nlohmann::json& raw() const { return *value_; }

 private:
  const nlohmann::json& at(std::string_view key) const;
  const nlohmann::json* value_;
  const JsonSource* source_;
  std::string path_;
  void note_asked(std::string_view key) const;
  mutable std::vector<std::string> used_;
  mutable std::vector<std::string> asked_;  // for finish()'s message
};

// A view of one JSON array.
class JsonArray {
 public:
  JsonArray(const nlohmann::json& value, const JsonSource& source, std::string path);
  JsonArray(const nlohmann::json&&, const JsonSource&, std::string) = delete;
  JsonArray(const nlohmann::json&, const JsonSource&&, std::string) = delete;

  std::size_t size() const { return value_->size(); }
  const nlohmann::json& value(std::size_t i) const { return (*value_)[i]; }
  double number(std::size_t i, const Interval& range = Interval::any()) const;
  std::int64_t integer(std::size_t i, std::int64_t lo, std::int64_t hi) const;
  std::string string(std::size_t i) const;
  std::string choice(std::size_t i, std::initializer_list<const char*> allowed) const;
  Rect4 rect(std::size_t i, bool strict = true) const;
  JsonObject object(std::size_t i) const;
  JsonArray array(std::size_t i, std::size_t min_size = 0, std::size_t max_size = SIZE_MAX) const;

  [[noreturn]] void fail(std::size_t i, const std::string& message) const;
  [[noreturn]] void fail_here(const std::string& message) const;
  std::string item_path(std::size_t i) const;
  const std::string& path() const { return path_; }
  const JsonSource& source() const { return *source_; }

 private:
  const nlohmann::json* value_;
  const JsonSource* source_;
  std::string path_;
};

// The deepest nesting of arrays and objects any input file may have (the deepest file of the
// program needs 6): deeper text is refused as soon as the parser reaches it.
inline constexpr std::size_t kMaxJsonDepth = 64;

// Parses JSON text from `file`. A key that appears twice in one object is refused, naming the
// key and both lines (both columns within a JSON Lines record); nesting deeper than
// kMaxJsonDepth is refused where it starts. A syntax error, or a number that overflows a double (1e400),
// is an InputError naming the file, the line (`line` for a JSON Lines record, else the line in
// the text), the field where parsing stopped and the column.
nlohmann::json parse_json_text(std::string_view text, const std::string& file, std::size_t line = 0);

// Empties `value` without allocating. nlohmann's destructor moves the items of an array into a
// stack vector of the same size first, which under memory pressure throws std::bad_alloc from a
// destructor (std::terminate); readers of large documents tear them down with this instead.
void release_json(nlohmann::json& value) noexcept;

// A scope guard that releases a document with release_json when it ends, errors included.
class JsonTeardown {
 public:
  explicit JsonTeardown(nlohmann::json& value) : value_(value) {}
  ~JsonTeardown() { release_json(value_); }
  JsonTeardown(const JsonTeardown&) = delete;
  JsonTeardown& operator=(const JsonTeardown&) = delete;

 private:
  nlohmann::json& value_;
};

// Reads and parses a whole JSON file: a missing file, a directory or a syntax error is an
// InputError naming it.
nlohmann::json read_json_file(const std::filesystem::path& path);

}  // namespace engine
