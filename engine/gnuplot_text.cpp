#include "engine/gnuplot_text.hpp"

#include <cctype>

namespace engine {

namespace {

bool is_control(char ch) {
  const auto c = static_cast<unsigned char>(ch);
  return c < 0x20 || c == 0x7f;
}

bool is_word_char(char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; }

// The word of code that ends right before `end` (skipping blanks), e.g. "output" in
// "set output '".
std::string_view word_before(std::string_view code, std::size_t end) {
  while (end > 0 && (code[end - 1] == ' ' || code[end - 1] == '\t')) --end;
  std::size_t begin = end;
  while (begin > 0 && is_word_char(code[begin - 1])) --begin;
  if (begin == end && end > 0) return code.substr(end - 1, 1);  // a single punctuation character
  return code.substr(begin, end - begin);
}

}  // namespace

std::string gnuplot_string(std::string_view text) {
  std::string out = "'";
  for (const char ch : text) {
    if (ch == '\'')
      out += "''";
    else if (is_control(ch))
      out += ' ';
    else
      out += ch;
  }
  return out + "'";
}

std::string gnuplot_comment(std::string_view text) {
  std::string out;
  for (const char ch : text) out += is_control(ch) ? ' ' : ch;
  while (!out.empty() && (out.back() == '\\' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string gnuplot_script_risk(std::string_view script) {
  // The code outside literals, line by line; literals are checked as they are met.
  std::string code;  // the current logical line's code (continuations joined)
  std::size_t line = 1;
  auto where = [&] { return "line " + std::to_string(line) + ": "; };
  auto check_code = [&]() -> std::string {
    static const char* const words[] = {"system", "load", "call", "eval", "pipe", "shell"};
    std::size_t i = 0;
    while (i < code.size() && (code[i] == ' ' || code[i] == '\t')) ++i;
    if (i < code.size() && code[i] == '!') return where() + "a shell line ('!')";
    for (std::size_t j = 0; j < code.size(); ++j) {
      if (code[j] == '#') break;  // a comment to the end of the line
      if (!is_word_char(code[j]) || (j > 0 && is_word_char(code[j - 1]))) continue;
      std::size_t k = j;
      while (k < code.size() && is_word_char(code[k])) ++k;
      const std::string_view word = std::string_view(code).substr(j, k - j);
      for (const char* w : words)
        if (word == w) return where() + "the command word '" + std::string(word) + "'";
    }
    return {};
  };
  std::size_t i = 0;
  bool comment = false;
  while (i < script.size()) {
    const char ch = script[i];
    if (ch == '\n') {
      if (comment && !code.empty() && code.back() == '\\') return where() + "a comment continued onto the next line";
      const bool continued = !comment && !code.empty() && code.back() == '\\';
      if (!continued) {
        if (std::string r = check_code(); !r.empty()) return r;
        code.clear();
        comment = false;
      } else {
        code.pop_back();
      }
      ++line;
      ++i;
      continue;
    }
    if (comment) {
      code += ch;
      ++i;
      continue;
    }
    if (ch == '#') {
      comment = true;
      code += ch;
      ++i;
      continue;
    }
    if (ch == '`') return where() + "a backquote outside a single-quoted string";
    if (ch == '"') return where() + "a double-quoted string (gnuplot substitutes backquotes in it)";
    if (ch == '@') return where() + "a macro ('@')";
    if (ch == '\'') {
      const std::string_view before = word_before(code, code.size());
      const bool file_name = before == "plot" || before == "replot" || before == "output" || before == ",";
      std::string content;
      std::size_t j = i + 1;
      for (;; ++j) {
        if (j >= script.size()) return where() + "an unterminated string";
        if (script[j] == '\'') {
          if (j + 1 < script.size() && script[j + 1] == '\'') {
            content += '\'';
            ++j;
            continue;
          }
          break;
        }
        if (is_control(script[j])) return where() + "a control character inside a string";
        content += script[j];
      }
      if (file_name && !content.empty() && (content[0] == '<' || content[0] == '|'))
        return where() + "a file name that pipes from or to a command ('" + content.substr(0, 1) + "')";
      code += "''";
      i = j + 1;
      continue;
    }
    code += ch;
    ++i;
  }
  return check_code();
}

std::string gnuplot_skeleton(std::string_view script) {
  std::string out;
  bool comment = false;
  for (std::size_t i = 0; i < script.size(); ++i) {
    const char ch = script[i];
    if (ch == '\n') comment = false;
    if (comment) continue;  // a comment's text is no command
    if (ch == '#') comment = true;
    if (ch != '\'') {
      out += ch;
      continue;
    }
    // Skip the literal's content ('' inside it is a quote).
    std::size_t j = i + 1;
    while (j < script.size() && !(script[j] == '\'' && !(j + 1 < script.size() && script[j + 1] == '\''))) {
      if (script[j] == '\'') ++j;
      ++j;
    }
    out += "''";
    i = j;
  }
  return out;
}

}  // namespace engine
