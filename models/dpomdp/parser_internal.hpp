#pragma once
// Internal to the .dpomdp parser, shared by its files: dpomdp_parser.cpp (lines, checks, the
// gzip reading), dpomdp_preamble.cpp (the header sections) and dpomdp_entries.cpp (T:, O:, R:).
// What it implements is defined in docs/dpomdp.md ("The .dpomdp format as read here").
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "models/dpomdp/dpomdp_model.hpp"

namespace models::dpomdp::detail {

std::string trim(const std::string& s);
std::vector<std::string> tokens(const std::string& s);
bool is_integer(const std::string& t);
std::optional<double> to_number(const std::string& t);

struct Line {
  std::size_t number;
  std::string text;
};

class Parser {
 public:
  Parser(const std::string& text, std::string source);
  Model run();

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& what) const;

  // ---- preamble (dpomdp_preamble.cpp) ------------------------------------------------------
  static bool starts_with(const std::string& t, const char* key) { return t.rfind(key, 0) == 0; }
  void preamble();
  void parse_agents(const Line& line, const std::string& rest);
  void check_names(const Line& line, const std::vector<std::string>& names, const char* what) const;
  std::vector<std::string> names_or_count(const Line& line, const std::string& rest, const char* prefix,
                                          const char* what) const;
  std::vector<std::vector<std::string>> per_agent(const Line& line, const std::string& rest, const char* prefix,
                                                  const char* what);
  void parse_start(const Line& line);

  // ---- entries (dpomdp_entries.cpp) --------------------------------------------------------
  int state_index(const Line& line, const std::string& t) const;
  std::vector<int> states_of(const Line& line, const std::string& field) const;
  std::vector<int> joint_of(const Line& line, const std::string& field, bool actions) const;
  std::vector<std::string> fields(const Line& line, bool& open) const;
  double probability(const Line& line, const std::string& t) const;
  std::vector<double> read_numbers(const Line& header, std::size_t count, const std::string& what,
                                   const std::vector<std::string>& keywords = {}, std::string* keyword = nullptr);
  void transition_entry(const Line& line);
  void observation_entry(const Line& line);
  std::size_t full_index(int a, int s, int s2, int o) const;
  void go_full(const Line& line);
  void set_reward(const Line& line, const std::vector<int>& ja, const std::vector<int>& s, const std::vector<int>& s2,
                  const std::vector<int>& jo, bool depends, const std::function<double(int, int)>& value);
  std::vector<int> range(int n) const;
  bool all(const std::vector<int>& v, int size) const;
  void reward_entry(const Line& line);

  // ---- checks (dpomdp_parser.cpp) ----------------------------------------------------------
  void check_distribution(std::size_t line, const double* p, int size, const std::string& what) const;
  std::string joint_name(int ja) const;
  void finish();

  std::string source_;
  std::vector<Line> lines_;
  std::size_t pos_ = 0;
  std::size_t last_line_ = 0;
  Model m_;
  int ja_ = 0, jo_ = 0, S_ = 0;
  RowMatrix reward_sa_;
  std::vector<std::size_t> t_line_, o_line_;
};

}  // namespace models::dpomdp::detail
