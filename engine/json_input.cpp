#include "engine/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <sstream>

#include "engine/io/text_file.hpp"

namespace engine {

using nlohmann::json;

namespace {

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

std::string utf8_problem(std::string_view text) {
  static const char hex[] = "0123456789ABCDEF";
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t n = c < 0x80 ? 0 : (c & 0xE0) == 0xC0 ? 1 : (c & 0xF0) == 0xE0 ? 2 : (c & 0xF8) == 0xF0 ? 3 : 4;
    bool ok = n < 4 && c != 0xC0 && c != 0xC1 && c <= 0xF4 && i + n < text.size();
    for (std::size_t k = 1; ok && k <= n; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (ok && n > 0) {
      // No overlong 3- and 4-byte forms, no surrogates, nothing past U+10FFFF.
      const auto d = static_cast<unsigned char>(text[i + 1]);
      if (c == 0xE0 && d < 0xA0) ok = false;
      if (c == 0xED && d >= 0xA0) ok = false;
      if (c == 0xF0 && d < 0x90) ok = false;
      if (c == 0xF4 && d >= 0x90) ok = false;
    }
    if (!ok)
      return std::string("an invalid UTF-8 byte 0x") + hex[c >> 4] + hex[c & 15] + " at index " + std::to_string(i);
    i += n + 1;
  }
  return {};
}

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
  return quoted_list(std::vector<std::string>(items.begin(), items.end()));
}

std::string quoted_list(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) {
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
      const std::string known = quoted_list(asked_);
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

// A character iterator over the text that records how far the parser has read, so that events
// (a key, a nesting level too deep) can be placed at a line and column.
class TrackedIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  TrackedIterator() = default;
  TrackedIterator(const char* p, const char** furthest) : p_(p), furthest_(furthest) {}
  reference operator*() const { return *p_; }
  TrackedIterator& operator++() {
    *furthest_ = ++p_;
    return *this;
  }
  TrackedIterator operator++(int) {
    TrackedIterator t = *this;
    ++*this;
    return t;
  }
  bool operator==(const TrackedIterator& o) const { return p_ == o.p_; }
  bool operator!=(const TrackedIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_ = nullptr;
  const char** furthest_ = nullptr;
};

// Builds the document like nlohmann's own DOM parser, and also: stops at the first level past
// kMaxJsonDepth (so a file of a million '[' is refused at once, in linear time), refuses a key
// that appears twice in one object, and follows the keys and indices down to where a parse
// stops, to name the field.
class StrictBuilder : public nlohmann::json_sax<json> {
 public:
  explicit StrictBuilder(const char* const* furthest) : furthest_(furthest) {}
  json root;
  std::size_t position = 0;  // where parsing stopped (a character offset)
  std::string message;       // why; empty when it did not stop
  std::size_t first_key_offset = 0;  // of a duplicate key: the offset of its first occurrence
  std::string field() const {
    std::string out;
    for (const auto& f : frames_) {
      if (f.array)
        out = join_index(out, f.index);
      else if (!f.key.empty())
        out = join_key(out, f.key);
    }
    return out;
  }
  bool null() override { return value(nullptr); }
  bool boolean(bool b) override { return value(b); }
  bool number_integer(number_integer_t v) override { return value(v); }
  bool number_unsigned(number_unsigned_t v) override { return value(v); }
  bool number_float(number_float_t v, const string_t&) override { return value(v); }
  bool string(string_t& s) override { return value(std::move(s)); }
  bool binary(binary_t& b) override { return value(json::binary(std::move(b))); }
  bool start_object(std::size_t) override { return open(json::value_t::object, false); }
  bool key(string_t& k) override {
    Frame& f = frames_.back();
    f.key = k;
    const std::size_t at = key_start();
    const auto [it, fresh] = f.key_offsets.emplace(k, at);
    if (!fresh) {
      first_key_offset = it->second;
      position = at;
      message = "duplicate key \"" + k + "\"";
      return false;
    }
    slot_ = &(*f.value)[k];
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(json::value_t::array, true); }
  bool end_array() override { return close(); }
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
    if (message.empty()) message = "not valid JSON";
    next_element();  // the token that failed is the next element of an array
    return false;
  }
  bool duplicate() const { return message.rfind("duplicate key", 0) == 0; }
  bool too_deep() const { return deep_; }

 private:
  struct Frame {
    json* value;
    bool array;
    std::size_t index = 0;
    std::string key;
    bool fresh = true;  // no element seen yet
    std::map<std::string, std::size_t, std::less<>> key_offsets;  // objects: where each key was
  };
  std::size_t offset() const { return static_cast<std::size_t>(*furthest_ - base_); }
  // Just past the opening quote of the key the parser has read (it stops right after the
  // closing quote): a quote preceded by an even number of backslashes.
  std::size_t key_start() const {
    std::size_t j = offset() >= 2 ? offset() - 2 : 0;
    for (; j > 0; --j) {
      if (base_[j] != '"') continue;
      std::size_t slashes = 0;
      while (slashes < j && base_[j - 1 - slashes] == '\\') ++slashes;
      if (slashes % 2 == 0) break;
    }
    return j + 1;
  }
  void next_element() {
    if (!frames_.empty() && frames_.back().array) {
      if (!frames_.back().fresh) ++frames_.back().index;
      frames_.back().fresh = false;
    }
  }
  // Where a new value goes: the root, the end of the innermost array, or the slot of its key.
  json* place(json&& v) {
    next_element();
    if (frames_.empty()) {
      root = std::move(v);
      return &root;
    }
    if (frames_.back().array) {
      frames_.back().value->push_back(std::move(v));
      return &frames_.back().value->back();
    }
    *slot_ = std::move(v);
    return slot_;
  }
  template <class V>
  bool value(V&& v) {
    place(json(std::forward<V>(v)));
    return true;
  }
  bool open(json::value_t type, bool array) {
    if (frames_.size() >= kMaxJsonDepth) {
      next_element();
      deep_ = true;
      position = offset();
      message = "expected at most " + std::to_string(kMaxJsonDepth) + " nested arrays and objects";
      return false;
    }
    json* v = place(json(type));
    frames_.push_back(Frame{v, array, 0, {}, true, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
  const char* const* furthest_;
  const char* base_ = *furthest_;
  std::vector<Frame> frames_;
  json* slot_ = nullptr;
  bool deep_ = false;
};

// The 1-based line and column of a character offset.
std::pair<std::size_t, std::size_t> line_and_column(std::string_view text, std::size_t pos) {
  pos = std::min(pos, text.size());
  std::size_t text_line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < pos; ++i) {
    if (text[i] == '\n') {
      ++text_line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {text_line, column};
}

}  // namespace

void release_json(json& value) noexcept {
  if (value.is_array()) {
    auto& items = value.get_ref<json::array_t&>();
    while (!items.empty()) {
      release_json(items.back());
      items.pop_back();
    }
  } else if (value.is_object()) {
    auto& fields = value.get_ref<json::object_t&>();
    while (!fields.empty()) {
      release_json(fields.begin()->second);
      fields.erase(fields.begin());
    }
  }
}

json parse_json_text(std::string_view text, const std::string& file, std::size_t line) {
  const char* furthest = text.data();
  StrictBuilder builder(&furthest);
  const TrackedIterator first(text.data(), &furthest), last(text.data() + text.size(), &furthest);
  bool ok = false;
  try {
    ok = json::sax_parse(first, last, &builder);
  } catch (const std::bad_alloc&) {
    release_json(builder.root);  // what nlohmann's destructor would allocate for, done without
    throw;
  }
  if (ok) return std::move(builder.root);
  release_json(builder.root);
  const auto [text_line, column] = line_and_column(text, builder.position);
  const std::size_t shown_line = line > 0 ? line + text_line - 1 : text_line;
  if (builder.duplicate()) {
    // Both places: lines for a whole file, columns within one JSON Lines record.
    const auto [first_line, first_column] = line_and_column(text, builder.first_key_offset);
    const std::string where = line > 0 || first_line == text_line
                                  ? "at columns " + std::to_string(first_column) + " and " + std::to_string(column) +
                                        (line > 0 ? "" : " of this line")
                                  : "at lines " + std::to_string(first_line) + " and " + std::to_string(text_line);
    throw InputError(file, builder.field(), builder.message + " " + where + ": expected each key once in an object",
                     shown_line);
  }
  throw InputError(file, builder.field(), "not valid JSON (column " + std::to_string(column) + "): " + builder.message,
                   shown_line);
}

json read_json_file(const std::filesystem::path& path) {
  return parse_json_text(read_text_file(path), path.string());
}

}  // namespace engine
