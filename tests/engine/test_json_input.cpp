// The one strict JSON reader (engine/json_input.hpp): every message names the file, the JSON
// path and what was expected.
#include <fstream>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "engine/json_input.hpp"
#include "tests/test_temp_dir.hpp"

using engine::InputError;
using engine::Interval;
using engine::JsonObject;
using engine::JsonSource;
using nlohmann::json;

namespace {

// The InputError thrown by `f`.
template <class F>
InputError error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError");
  throw std::logic_error("unreachable");
}

const json kDoc = json::parse(R"({"a": {"x": 1.5, "n": 3, "s": "hi", "b": true, "list": [1, 2, 3], "r": [0, 2, 0, 1]},
                                  "items": [{"k": "one"}, {"k": 7}]})");

}  // namespace

TEST_CASE("typed getters read values and defaults", "[engine][json_input]") {
  const JsonSource src{"c.json"};
  const JsonObject top(kDoc, src);
  const JsonObject a = top.object("a");
  CHECK(a.number("x", Interval::positive(2)) == 1.5);
  CHECK(a.integer("n", 0, 10) == 3);
  CHECK(a.string("s", 1) == "hi");
  CHECK(a.boolean("b"));
  CHECK(a.choice("s", {"hi", "ho"}) == "hi");
  CHECK(a.integers("list", 1, 3) == std::vector<std::int64_t>{1, 2, 3});
  CHECK(a.rect("r") == engine::Rect4{0, 2, 0, 1});
  CHECK(a.number_or("y", 7.0) == 7.0);
  CHECK(a.integer_or("m", -2, -5, 5) == -2);
  CHECK(a.string_or("t", "d") == "d");
  CHECK_FALSE(a.boolean_or("c", false));
  CHECK(top.array("items", 1, 5).object(0).string("k") == "one");
}

TEST_CASE("any finite double is a number; unbounded intervals say inf", "[engine][json_input]") {
  const json doc = json::parse(R"({"big": 1.7976931348623157e308, "small": -1.7976931348623157e308, "t": "x"})");
  const JsonSource src{"c.json"};
  const JsonObject o(doc, src);
  CHECK(o.number("big") == std::numeric_limits<double>::max());
  CHECK(o.number("small") == -std::numeric_limits<double>::max());
  CHECK(o.number("big", Interval::positive()) == std::numeric_limits<double>::max());
  CHECK_THAT(error_of([&] { o.number("t", Interval::positive()); }).what(),
             Catch::Equals("c.json: t: expected a number in (0, inf], got \"x\""));
}

TEST_CASE("a wrong type names the file, the path, what was expected and what was found", "[engine][json_input]") {
  const JsonSource src{"c.json"};
  const JsonObject top(kDoc, src);
  const InputError e = error_of([&] { top.object("a").number("s"); });
  CHECK(std::string(e.what()) == "c.json: a.s: expected a number in [-inf, inf], got \"hi\"");
  CHECK(e.file() == "c.json");
  CHECK(e.path() == "a.s");
  CHECK(e.line() == 0);
  CHECK_THAT(error_of([&] { top.array("items", 0).object(1).string("k"); }).what(),
             Catch::Equals("c.json: items[1].k: expected a string, got 7"));
  CHECK_THAT(error_of([&] { top.object("items"); }).what(), Catch::StartsWith("c.json: items: expected an object, got ["));
  CHECK_THAT(error_of([&] { top.object("a").integer("x", 0, 9); }).what(),
             Catch::Equals("c.json: a.x: expected an integer in [0, 9], got 1.5"));
  CHECK_THAT(error_of([&] { top.object("a").choice("s", {"yes", "no"}); }).what(),
             Catch::Equals("c.json: a.s: expected one of \"yes\", \"no\", got \"hi\""));
  CHECK_THAT(error_of([&] { top.object("a").rect("list"); }).what(),
             Catch::Contains("c.json: a.list: expected a rectangle [x0, x1, y0, y1]"));
  const json not_object = json::array();
  CHECK_THAT(error_of([&] { JsonObject(not_object, src); }).what(),
             Catch::Equals("c.json: (top level): expected an object, got []"));
}

TEST_CASE("a missing field names its path", "[engine][json_input]") {
  const JsonSource src{"c.json"};
  const JsonObject top(kDoc, src);
  CHECK_THAT(error_of([&] { top.object("a").number("zz"); }).what(), Catch::Equals("c.json: a.zz: missing required field"));
}

TEST_CASE("an unknown key is rejected by only() and by finish()", "[engine][json_input]") {
  const JsonSource src{"c.json"};
  const JsonObject top(kDoc, src);
  const JsonObject a = top.object("a");
  CHECK_THAT(error_of([&] { a.only({"x", "n", "s", "b", "list"}); }).what(),
             Catch::Equals("c.json: a.r: unknown key (known keys: \"x\", \"n\", \"s\", \"b\", \"list\")"));
  a.number("x");
  a.integer("n", 0, 5);
  a.has("s");  // asking is not reading
  CHECK_THAT(error_of([&] { a.finish(); }).what(),
             Catch::Equals("c.json: a.b: unknown key (known keys: \"x\", \"n\", \"s\")"));
}

TEST_CASE("an out-of-range value names the range and the value", "[engine][json_input]") {
  const JsonSource src{"c.json", 12};
  const JsonObject top(kDoc, src);
  const InputError e = error_of([&] { top.object("a").number("x", Interval{0.0, 1.0, false, true}); });
  CHECK(std::string(e.what()) == "c.json:12: a.x: expected a number in [0, 1), got 1.5");
  CHECK(e.line() == 12);
  CHECK_THAT(error_of([&] { top.object("a").integers("list", 1, 2); }).what(),
             Catch::Equals("c.json:12: a.list[2]: expected an integer in [1, 2], got 3"));
  CHECK_THAT(error_of([&] { top.array("items", 3); }).what(),
             Catch::Equals("c.json:12: items: expected an array of at least 3 items, got 2 items"));
  const json big = json::parse(R"({"n": 18446744073709551615})");
  CHECK_THAT(error_of([&] { JsonObject(big, src).integer("n", 0, 10); }).what(),
             Catch::Contains("n: expected an integer in [0, 10], got 18446744073709551615"));
}

TEST_CASE("syntax errors and overflowing numbers name the file, line, field and column", "[engine][json_input]") {
  const InputError e = error_of([] { engine::parse_json_text("{\"a\": {\"b\": [1,\n 2, 1e400]}}", "t.json"); });
  CHECK(e.file() == "t.json");
  CHECK(e.line() == 2);
  CHECK(e.path() == "a.b[2]");
  CHECK_THAT(e.what(), Catch::StartsWith("t.json:2: a.b[2]: not valid JSON (column"));
  // A JSON Lines record: the caller's line.
  CHECK(error_of([] { engine::parse_json_text("{\"a\": tru}", "d.jsonl", 7); }).line() == 7);
}

TEST_CASE("files that cannot be read are InputErrors naming them", "[engine][json_input]") {
  const auto dir = test_support::fresh_temp_dir("json_input");
  CHECK_THAT(error_of([&] { engine::read_json_file(dir); }).what(), Catch::Contains("is a directory"));
  CHECK_THAT(error_of([&] { engine::read_json_file(dir / "none.json"); }).what(),
             Catch::Contains((dir / "none.json").string() + ": cannot open file"));
  std::ofstream(dir / "bad.json") << "{\"a\": }";
  CHECK_THAT(error_of([&] { engine::read_json_file(dir / "bad.json"); }).what(),
             Catch::StartsWith((dir / "bad.json").string() + ":1: a: not valid JSON"));
}
