#include "engine/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/text_file.hpp"

namespace engine {

using nlohmann::json;

namespace {

std::string error_text(const std::string& file, const std::string& path, const std::string& message, std::size_t line) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (!path.empty()) s += path + ": ";
  return s + message;
}

// The path of an error about a view: the root is named, never left blank.
const std::string& shown(const std::string& path) {
  static const std::string top = "(top level)";
  return path.empty() ? top : path;
}

std::string join_key(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  std::string s = path;
  s += '.';
  s += key;
  return s;
}

std::string join_index(const std::string& path, std::size_t i) {
  std::string s = path;
  s += '[';
  s += std::to_string(i);
  s += ']';
  return s;
}

std::string integer_range(std::int64_t lo, std::int64_t hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

// The checks shared by object fields and array items; `fail` names the place.
template <class Fail>
double read_number(const json& v, const Interval& range, Fail&& fail) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !range.contains(v.get<double>()))
    fail("expected a number in " + range.describe() + ", got " + describe_json(v));
  return v.get<double>();
}

template <class Fail>
std::int64_t read_integer(const json& v, std::int64_t lo, std::int64_t hi, Fail&& fail) {
  const auto expected = [&] { return "expected an integer in " + integer_range(lo, hi) + ", got " + describe_json(v); };
  if (!v.is_number_integer()) fail(expected());
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) fail(expected());
  const auto x = v.get<std::int64_t>();
  if (x < lo || x > hi) fail(expected());
  return x;
}

template <class Fail>
std::string read_string(const json& v, std::size_t min_length, Fail&& fail) {
  if (!v.is_string()) fail("expected a string, got " + describe_json(v));
  const auto& s = v.get_ref<const std::string&>();
  if (s.size() < min_length) fail(min_length == 1 ? "expected a non-empty string" : "expected a string of at least " + std::to_string(min_length) + " characters");
  return s;
}

template <class Fail>
std::string read_choice(const json& v, std::initializer_list<const char*> allowed, Fail&& fail) {
  const std::string expected = "expected one of " + quoted_list(allowed) + ", got ";
  if (!v.is_string()) fail(expected + describe_json(v));
  const auto& s = v.get_ref<const std::string&>();
  for (const char* a : allowed)
    if (s == a) return s;
  fail(expected + describe_json(v));
  return {};  // not reached: fail() throws
}

template <class Fail>
Rect4 read_rect(const json& v, bool strict, Fail&& fail) {
  const std::string expected = strict ? "expected a rectangle [x0, x1, y0, y1] with x0 < x1 and y0 < y1, got "
                                      : "expected a rectangle [x0, x1, y0, y1] with x0 <= x1 and y0 <= y1, got ";
  if (!v.is_array() || v.size() != 4) fail(expected + describe_json(v));
  Rect4 c{};
  for (std::size_t i = 0; i < 4; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) fail(expected + describe_json(v));
    c[i] = v[i].get<double>();
  }
  const bool ok = strict ? c[0] < c[1] && c[2] < c[3] : c[0] <= c[1] && c[2] <= c[3];
  if (!ok) fail(expected + describe_json(v));
  return c;
}

template <class Fail>
void check_array(const json& v, std::size_t min_size, std::size_t max_size, Fail&& fail) {
  std::string expected = "expected an array";
  if (min_size == 1 && max_size == SIZE_MAX)
    expected = "expected a non-empty array";
  else if (min_size == max_size)
    expected += " of " + std::to_string(min_size) + " items";
  else if (max_size != SIZE_MAX)
    expected += " of " + std::to_string(min_size) + " to " + std::to_string(max_size) + " items";
  else if (min_size > 0)
    expected += " of at least " + std::to_string(min_size) + " items";
  if (!v.is_array()) fail(expected + ", got " + describe_json(v));
  if (v.size() < min_size || v.size() > max_size) fail(expected + ", got " + std::to_string(v.size()) + " items");
}

}  // namespace

InputError::InputError(std::string file, std::string path, std::string message, std::size_t line)
    : std::runtime_error(error_text(file, path, message, line)),
      file_(std::move(file)),
      path_(std::move(path)),
      message_(std::move(message)),
      line_(line) {}

void JsonSource::fail(const std::string& path, const std::string& message) const {
  throw InputError(file, path, message, line);
}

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

std::string describe_json(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string quoted_list(std::initializer_list<const char*> items) {
  std::string out;
  for (const char* item : items) {
    if (!out.empty()) out += ", ";
    out += '"';
    out += item;
    out += '"';
  }
  return out;
}

// --- JsonObject ---

JsonObject::JsonObject(const json& value, const JsonSource& source, std::string path)
    : value_(&value), source_(&source), path_(std::move(path)) {
  if (!value.is_object()) fail_here("expected an object, got " + describe_json(value));
}

void JsonObject::note_asked(std::string_view key) const {
  if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) asked_.emplace_back(key);
}

bool JsonObject::has(std::string_view key) const {
  note_asked(key);
  return value_->contains(key);
}

const json& JsonObject::at(std::string_view key) const {
  note_asked(key);
  const auto it = value_->find(key);
  if (it == value_->end()) fail(key, "missing required field");
  if (std::find(used_.begin(), used_.end(), key) == used_.end()) used_.emplace_back(key);
  return *it;
}

const json& JsonObject::value(std::string_view key) const { return at(key); }

double JsonObject::number(std::string_view key, const Interval& range) const {
  return read_number(at(key), range, [&](const std::string& m) { fail(key, m); });
}

double JsonObject::number_or(std::string_view key, double fallback, const Interval& range) const {
  return has(key) ? number(key, range) : fallback;
}

std::int64_t JsonObject::integer(std::string_view key, std::int64_t lo, std::int64_t hi) const {
  return read_integer(at(key), lo, hi, [&](const std::string& m) { fail(key, m); });
}

std::int64_t JsonObject::integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const {
  return has(key) ? integer(key, lo, hi) : fallback;
}

std::uint64_t JsonObject::unsigned_integer(std::string_view key) const {
  const json& v = at(key);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
    fail(key, "expected a non-negative integer, got " + describe_json(v));
  return v.get<std::uint64_t>();
}

bool JsonObject::boolean(std::string_view key) const {
  const json& v = at(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + describe_json(v));
  return v.get<bool>();
}

bool JsonObject::boolean_or(std::string_view key, bool fallback) const { return has(key) ? boolean(key) : fallback; }

std::string JsonObject::string(std::string_view key, std::size_t min_length) const {
  return read_string(at(key), min_length, [&](const std::string& m) { fail(key, m); });
}

std::string JsonObject::string_or(std::string_view key, const std::string& fallback, std::size_t min_length) const {
  return has(key) ? string(key, min_length) : fallback;
}

std::string JsonObject::choice(std::string_view key, std::initializer_list<const char*> allowed) const {
  return read_choice(at(key), allowed, [&](const std::string& m) { fail(key, m); });
}

std::vector<double> JsonObject::numbers(std::string_view key, const Interval& range) const {
  const JsonArray a = array(key, 1);
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(a.number(i, range));
  return out;
}

std::vector<std::int64_t> JsonObject::integers(std::string_view key, std::int64_t lo, std::int64_t hi) const {
  const JsonArray a = array(key, 1);
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(a.integer(i, lo, hi));
  return out;
}

std::vector<std::string> JsonObject::choices(std::string_view key, std::initializer_list<const char*> allowed) const {
  const JsonArray a = array(key, 1);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(a.choice(i, allowed));
  return out;
}

Rect4 JsonObject::rect(std::string_view key, bool strict) const {
  return read_rect(at(key), strict, [&](const std::string& m) { fail(key, m); });
}

std::array<double, 2> JsonObject::point(std::string_view key) const {
  const json& v = at(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
    fail(key, "expected a point [x, y], got " + describe_json(v));
  return {v[0].get<double>(), v[1].get<double>()};
}

JsonObject JsonObject::object(std::string_view key) const { return JsonObject(at(key), *source_, key_path(key)); }

JsonArray JsonObject::array(std::string_view key, std::size_t min_size, std::size_t max_size) const {
  const json& v = at(key);
  check_array(v, min_size, max_size, [&](const std::string& m) { fail(key, m); });
  return JsonArray(v, *source_, key_path(key));
}

std::vector<std::string> JsonObject::keys() const {
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

void JsonObject::only(std::initializer_list<const char*> known) const {
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) fail(it.key(), "unknown key (known keys: " + quoted_list(known) + ")");
  }
}

void JsonObject::finish() const {
  for (auto it = value_->begin(); it != value_->end(); ++it)
    if (std::find(used_.begin(), used_.end(), it.key()) == used_.end()) {
      std::string known;
      for (const std::string& k : asked_) known += (known.empty() ? "\"" : ", \"") + k + "\"";
      fail(it.key(), known.empty() ? "unknown key (no keys are expected here)" : "unknown key (known keys: " + known + ")");
    }
}

void JsonObject::fail(std::string_view key, const std::string& message) const { source_->fail(key_path(key), message); }

void JsonObject::fail_here(const std::string& message) const { source_->fail(shown(path_), message); }

std::string JsonObject::key_path(std::string_view key) const { return join_key(path_, key); }

// --- JsonArray ---

JsonArray::JsonArray(const json& value, const JsonSource& source, std::string path)
    : value_(&value), source_(&source), path_(std::move(path)) {
  if (!value.is_array()) fail_here("expected an array, got " + describe_json(value));
}

double JsonArray::number(std::size_t i, const Interval& range) const {
  return read_number(value(i), range, [&](const std::string& m) { fail(i, m); });
}

std::int64_t JsonArray::integer(std::size_t i, std::int64_t lo, std::int64_t hi) const {
  return read_integer(value(i), lo, hi, [&](const std::string& m) { fail(i, m); });
}

std::string JsonArray::string(std::size_t i) const {
  return read_string(value(i), 0, [&](const std::string& m) { fail(i, m); });
}

std::string JsonArray::choice(std::size_t i, std::initializer_list<const char*> allowed) const {
  return read_choice(value(i), allowed, [&](const std::string& m) { fail(i, m); });
}

Rect4 JsonArray::rect(std::size_t i, bool strict) const {
  return read_rect(value(i), strict, [&](const std::string& m) { fail(i, m); });
}

JsonObject JsonArray::object(std::size_t i) const { return JsonObject(value(i), *source_, item_path(i)); }

JsonArray JsonArray::array(std::size_t i, std::size_t min_size, std::size_t max_size) const {
  check_array(value(i), min_size, max_size, [&](const std::string& m) { fail(i, m); });
  return JsonArray(value(i), *source_, item_path(i));
}

void JsonArray::fail(std::size_t i, const std::string& message) const { source_->fail(item_path(i), message); }

void JsonArray::fail_here(const std::string& message) const { source_->fail(shown(path_), message); }

std::string JsonArray::item_path(std::size_t i) const { return join_index(path_, i); }

// --- parsing ---

namespace {

// Follows the keys and indices down to where a parse stops, to name the field.
class Locator : public nlohmann::json_sax<json> {
 public:
  std::size_t position = 0;
  std::string message;
  std::string field() const {
    std::string out;
    for (const auto& f : stack_) {
      if (f.array)
        out = join_index(out, f.index);
      else if (!f.key.empty())
        out = join_key(out, f.key);
    }
    return out;
  }
  bool null() override { return element(); }
  bool boolean(bool) override { return element(); }
  bool number_integer(number_integer_t) override { return element(); }
  bool number_unsigned(number_unsigned_t) override { return element(); }
  bool number_float(number_float_t, const string_t&) override { return element(); }
  bool string(string_t&) override { return element(); }
  bool binary(binary_t&) override { return element(); }
  bool start_object(std::size_t) override {
    element();
    stack_.push_back({false, 0, {}, true});
    return true;
  }
  bool key(string_t& k) override {
    if (!stack_.empty()) stack_.back().key = k;
    return true;
  }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override {
    element();
    stack_.push_back({true, 0, {}, true});
    return true;
  }
  bool end_array() override { return end(); }
  bool parse_error(std::size_t pos, const std::string&, const nlohmann::detail::exception& ex) override {
    position = pos;
    message = ex.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: ..." -> the reason.
    if (message.rfind("[json.exception.", 0) == 0) {
      const auto close = message.find("] ");
      const auto colon = message.find(": ", close == std::string::npos ? 0 : close);
      message = colon != std::string::npos && message.find("parse error") != std::string::npos
                    ? message.substr(colon + 2)
                    : message.substr(close == std::string::npos ? 0 : close + 2);
    }
    element();  // the token that failed is the next element of an array
    return false;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
    bool fresh;  // no element seen yet
  };
  // A new value starts inside the innermost container.
  bool element() {
    if (!stack_.empty() && stack_.back().array) {
      if (!stack_.back().fresh) ++stack_.back().index;
      stack_.back().fresh = false;
    }
    return true;
  }
  bool end() {
    if (!stack_.empty()) stack_.pop_back();
    return true;
  }
  std::vector<Frame> stack_;
};

}  // namespace

json parse_json_text(std::string_view text, const std::string& file, std::size_t line) {
  json doc = json::parse(text, nullptr, false);
  if (!doc.is_discarded()) return doc;
  Locator locator;
  json::sax_parse(text, &locator);
  const std::size_t pos = std::min(locator.position, text.size());
  std::size_t text_line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < pos; ++i) {
    if (text[i] == '\n') {
      ++text_line;
      column = 1;
    } else {
      ++column;
    }
  }
  const std::string reason = locator.message.empty() ? std::string("not valid JSON") : locator.message;
  throw InputError(file, locator.field(), "not valid JSON (column " + std::to_string(column) + "): " + reason,
                   line > 0 ? line + text_line - 1 : text_line);
}

json read_json_file(const std::filesystem::path& path) {
  return parse_json_text(read_text_file(path), path.string());
}

}  // namespace engine
