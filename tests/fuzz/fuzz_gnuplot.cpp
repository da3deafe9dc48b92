// libFuzzer target: the gnuplot writer's escaping (engine/gnuplot_text.*, the figure scripts of
// experiments/sweep/figures.cpp). The input is split at NUL bytes into a figure title, a figure
// name and a text for gnuplot_string; the figure script made from them must pass
// engine::gnuplot_script_risk (no line through which gnuplot could run a command: no backquote,
// double quote, macro, system/load/call/eval/pipe/shell, '!' line or piped file name outside
// single-quoted literals, no control character inside one), must have the same skeleton as the
// script of a plain title and name (the text stayed inside its literals), and every literal must
// read back as the text with its control characters made spaces. Any failure aborts.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/gnuplot_text.hpp"
#include "experiments/sweep/figures.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& script) {
  std::fprintf(stderr, "fuzz_gnuplot: %s\n--- script ---\n%s\n", what.c_str(), script.c_str());
  std::abort();
}

std::vector<experiments::SummaryRow> rows() {
  std::vector<experiments::SummaryRow> out;
  for (int K : {10, 20})
    for (auto a : {experiments::algorithm_named("poem"), experiments::algorithm_named("isem"), experiments::algorithm_named("frequency")}) {
      experiments::SummaryRow r;
      r.group = {a, 0.85, K, 2, 1};
      for (const char* m : {"test_value", "onpolicy_value"}) r.metrics[m] = experiments::Statistic{1.5, 0.25, 0.1, 3};
      out.push_back(r);
    }
  return out;
}

std::string script_of(const std::string& title, const std::string& name) {
  experiments::FigureSpec spec;
  spec.name = name;
  spec.title = title;
  spec.x = "K";
  static const std::vector<experiments::ReferenceRow> references{
      {"expert", 1.0, {2.0, 0.1, 0.1, 3}, {1, 0, 0, 3}, {0, 0, 0, 3}},
      {"behaviour", 0.85, {1.0, 0.1, 0.1, 3}, {1, 0, 0, 3}, {0, 0, 0, 3}}};
  static const auto figure_rows = rows();
  return experiments::figure_gnuplot_script(figure_rows, references, spec, "test_value", "fig_test_value_" + name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> fields{""};
  for (char c : input) {
    if (c == '\0' && fields.size() < 3)
      fields.emplace_back();
    else
      fields.back() += c;
  }
  fields.resize(3);
  const std::string& title = fields[0];
  const std::string name = fields[1].empty() ? "k" : fields[1];

  const std::string script = script_of(title, name);
  if (const std::string risk = engine::gnuplot_script_risk(script); !risk.empty()) fail(risk, script);
  if (engine::gnuplot_skeleton(script) != engine::gnuplot_skeleton(script_of("T", "k")))
    fail("the text changed the script outside its literals", script);

  // A literal reads back as its text (quotes doubled, control characters made spaces).
  const std::string literal = engine::gnuplot_string(fields[2]);
  std::string expected;
  for (char c : fields[2]) expected += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? ' ' : c;
  std::string decoded;
  if (literal.size() < 2 || literal.front() != '\'' || literal.back() != '\'') fail("not a literal", literal);
  for (std::size_t i = 1; i + 1 < literal.size(); ++i) {
    if (literal[i] == '\'') {
      if (literal[i + 1] != '\'') fail("an undoubled quote inside the literal", literal);
      ++i;
    }
    decoded += literal[i];
  }
  if (decoded != expected) fail("the literal does not read back as the text", literal);
  if (const std::string risk = engine::gnuplot_script_risk("set title " + literal + "\n"); !risk.empty())
    fail(risk, literal);
  return 0;
}
