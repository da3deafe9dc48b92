#pragma once
// Strict reading of the scenario JSON: every key must be known, every value of the expected
// type and range. Errors name the file, the key path and what was expected, e.g.
//   configs/scenarios/sar.json: robot_types.ugv.max_speed: expected a number in (0, 100], got -1
// Only the scenario loader and the robot types' own parameter parsers use this; the rest of
// the models code sees typed structs.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "models/motion/geometry.hpp"

namespace models {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numeric interval; open ends exclude the bound.
struct Interval {
  double lo = -1e300, hi = 1e300;
  bool lo_open = false, hi_open = false;
  static Interval closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Interval positive(double hi = 1e300) { return {0.0, hi, true, false}; }
  static Interval non_negative(double hi = 1e300) { return {0.0, hi, false, false}; }
  bool contains(double v) const;
  std::string describe() const;
};

class ConfigArray;

// A view of one JSON object at a key path within a file. Call finish() when done: it
// rejects every key that was not read.
class ConfigObject {
 public:
  ConfigObject(const nlohmann::json& value, std::shared_ptr<const std::string> file, std::string path);

  bool has(std::string_view key) const;
  double number(std::string_view key, const Interval& range);
  int integer(std::string_view key, int lo, int hi);
  bool boolean(std::string_view key);
  std::string string(std::string_view key);
  // [x0, x1, y0, y1] with x0 < x1, y0 < y1.
  motion::Rect rect(std::string_view key);
  // [x, y].
  motion::Vec2 point(std::string_view key);
  ConfigObject object(std::string_view key);
  ConfigArray array(std::string_view key, std::size_t min_size, std::size_t max_size);
  // The keys of this object, in sorted order (for objects keyed by name).
  std::vector<std::string> keys() const;
  void finish() const;

  [[noreturn]] void fail(std::string_view key, const std::string& expected) const;
  // Error about this object as a whole.
  [[noreturn]] void fail_here(const std::string& message) const;
  std::string key_path(std::string_view key) const;
  const std::string& path() const { return path_; }
  const std::shared_ptr<const std::string>& file() const { return file_; }

 private:
  const nlohmann::json& at(std::string_view key);
  const nlohmann::json* value_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::vector<std::string> used_;
};

// A view of one JSON array.
class ConfigArray {
 public:
  ConfigArray(const nlohmann::json& value, std::shared_ptr<const std::string> file, std::string path);
  std::size_t size() const;
  ConfigObject object(std::size_t i) const;
  double number(std::size_t i, const Interval& range) const;
  std::string string(std::size_t i) const;
  motion::Rect rect(std::size_t i) const;
  std::string item_path(std::size_t i) const;
  [[noreturn]] void fail(std::size_t i, const std::string& expected) const;

 private:
  const nlohmann::json* value_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
};

// Formats a number the way error messages show it (shortest round-trip form).
std::string format_number(double v);

}  // namespace models
