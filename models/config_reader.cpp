#include "models/config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace models {

using nlohmann::json;

namespace {

std::string describe_value(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string join_path(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  return path + "." + std::string(key);
}

[[noreturn]] void throw_error(const std::string& file, const std::string& path, const std::string& message) {
  throw ScenarioError(file + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + message);
}

double read_number(const json& v, const std::string& file, const std::string& path, const Interval& range) {
  if (!v.is_number()) throw_error(file, path, "expected a number in " + range.describe() + ", got " + describe_value(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || !range.contains(d))
    throw_error(file, path, "expected a number in " + range.describe() + ", got " + describe_value(v));
  return d;
}

motion::Rect read_rect(const json& v, const std::string& file, const std::string& path) {
  const std::string expected = "expected a rectangle [x0, x1, y0, y1] with x0 < x1 and y0 < y1";
  if (!v.is_array() || v.size() != 4) throw_error(file, path, expected + ", got " + describe_value(v));
  double c[4];
  for (std::size_t i = 0; i < 4; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      throw_error(file, path, expected + ", got " + describe_value(v));
    c[i] = v[i].get<double>();
  }
  if (!(c[0] < c[1] && c[2] < c[3])) throw_error(file, path, expected + ", got " + describe_value(v));
  return {c[0], c[1], c[2], c[3]};
}

}  // namespace

bool Interval::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(15);
  out << v;
  return out.str();
}

std::string Interval::describe() const {
  std::string s = lo_open ? "(" : "[";
  s += lo <= -1e300 ? "-inf" : format_number(lo);
  s += ", ";
  s += hi >= 1e300 ? "inf" : format_number(hi);
  s += hi_open ? ")" : "]";
  return s;
}

ConfigObject::ConfigObject(const json& value, std::shared_ptr<const std::string> file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {
  if (!value.is_object()) throw_error(*file_, path_, "expected an object, got " + describe_value(value));
}

bool ConfigObject::has(std::string_view key) const { return value_->contains(key); }

const json& ConfigObject::at(std::string_view key) {
  const auto it = value_->find(key);
  if (it == value_->end()) fail(key, "a required field (missing)");
  if (std::find(used_.begin(), used_.end(), key) == used_.end()) used_.emplace_back(key);
  return *it;
}

double ConfigObject::number(std::string_view key, const Interval& range) {
  return read_number(at(key), *file_, key_path(key), range);
}

int ConfigObject::integer(std::string_view key, int lo, int hi) {
  const json& v = at(key);
  const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number_integer()) fail(key, expected + ", got " + describe_value(v));
  const auto i = v.get<long long>();
  if (i < lo || i > hi) fail(key, expected + ", got " + describe_value(v));
  return static_cast<int>(i);
}

bool ConfigObject::boolean(std::string_view key) {
  const json& v = at(key);
  if (!v.is_boolean()) fail(key, "true or false, got " + describe_value(v));
  return v.get<bool>();
}

std::string ConfigObject::string(std::string_view key) {
  const json& v = at(key);
  if (!v.is_string()) fail(key, "a string, got " + describe_value(v));
  return v.get<std::string>();
}

motion::Rect ConfigObject::rect(std::string_view key) { return read_rect(at(key), *file_, key_path(key)); }

motion::Vec2 ConfigObject::point(std::string_view key) {
  const json& v = at(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
    fail(key, "a point [x, y], got " + describe_value(v));
  return {v[0].get<double>(), v[1].get<double>()};
}

ConfigObject ConfigObject::object(std::string_view key) {
  const json& v = at(key);
  return ConfigObject(v, file_, key_path(key));
}

ConfigArray ConfigObject::array(std::string_view key, std::size_t min_size, std::size_t max_size) {
  const json& v = at(key);
  const std::string expected = "an array of " + std::to_string(min_size) + " to " + std::to_string(max_size) + " items";
  if (!v.is_array()) fail(key, expected + ", got " + describe_value(v));
  if (v.size() < min_size || v.size() > max_size)
    fail(key, expected + ", got " + std::to_string(v.size()) + " items");
  return ConfigArray(v, file_, key_path(key));
}

std::vector<std::string> ConfigObject::keys() const {
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

void ConfigObject::finish() const {
  for (auto it = value_->begin(); it != value_->end(); ++it)
    if (std::find(used_.begin(), used_.end(), it.key()) == used_.end())
      throw_error(*file_, key_path(it.key()), "unknown field");
}

void ConfigObject::fail(std::string_view key, const std::string& expected) const {
  throw_error(*file_, key_path(key), "expected " + expected);
}

void ConfigObject::fail_here(const std::string& message) const { throw_error(*file_, path_, message); }

std::string ConfigObject::key_path(std::string_view key) const { return join_path(path_, key); }

ConfigArray::ConfigArray(const json& value, std::shared_ptr<const std::string> file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

std::size_t ConfigArray::size() const { return value_->size(); }

std::string ConfigArray::item_path(std::size_t i) const { return path_ + "[" + std::to_string(i) + "]"; }

ConfigObject ConfigArray::object(std::size_t i) const { return ConfigObject((*value_)[i], file_, item_path(i)); }

double ConfigArray::number(std::size_t i, const Interval& range) const {
  return read_number((*value_)[i], *file_, item_path(i), range);
}

std::string ConfigArray::string(std::size_t i) const {
  const json& v = (*value_)[i];
  if (!v.is_string()) fail(i, "a string, got " + describe_value(v));
  return v.get<std::string>();
}

motion::Rect ConfigArray::rect(std::size_t i) const { return read_rect((*value_)[i], *file_, item_path(i)); }

void ConfigArray::fail(std::size_t i, const std::string& expected) const {
  throw_error(*file_, item_path(i), "expected " + expected);
}

}  // namespace models
