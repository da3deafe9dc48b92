// The .dpomdp parser's preamble (docs/dpomdp.md, "File format"): agents, discount, values,
// states, start, actions and observations, then the dense tables sized from them.
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "models/dpomdp/parser_internal.hpp"

namespace models::dpomdp::detail {

void Parser::preamble() {
  bool agents = false, discount = false, values = false, states = false, start = false, actions = false,
       observations = false;
  while (pos_ < lines_.size()) {
    const Line& line = lines_[pos_];
    const std::string& t = line.text;
    auto once = [&](bool& seen, const char* what) {
      if (seen) fail(line.number, std::string("a second '") + what + "' line");
      seen = true;
      ++pos_;
    };
    if (starts_with(t, "agents:")) {
      once(agents, "agents:");
      parse_agents(line, t.substr(7));
    } else if (starts_with(t, "discount:")) {
      once(discount, "discount:");
      const auto v = to_number(trim(t.substr(9)));
      if (!v || *v < 0.0 || *v > 1.0) fail(line.number, "expected 'discount: G' with G in [0, 1]");
      m_.discount = *v;
    } else if (starts_with(t, "values:")) {
      once(values, "values:");
      const std::string v = trim(t.substr(7));
      if (v == "reward") m_.costs = false;
      else if (v == "cost") m_.costs = true;
      else fail(line.number, "expected 'values: reward' or 'values: cost'");
    } else if (starts_with(t, "states:")) {
      once(states, "states:");
      m_.state_names = names_or_count(line, t.substr(7), "", "states");
    } else if (starts_with(t, "start include:") || starts_with(t, "start exclude:") || starts_with(t, "start:")) {
      if (!states) fail(line.number, "'start' before 'states:'");
      once(start, "start");
      parse_start(line);
    } else if (starts_with(t, "actions:")) {
      if (!agents) fail(line.number, "'actions:' before 'agents:'");
      once(actions, "actions:");
      m_.action_names = per_agent(line, t.substr(8), "", "actions");
    } else if (starts_with(t, "observations:")) {
      if (!agents) fail(line.number, "'observations:' before 'agents:'");
      once(observations, "observations:");
      m_.observation_names = per_agent(line, t.substr(13), "", "observations");
    } else {
      break;
    }
  }
  const std::size_t at = pos_ < lines_.size() ? lines_[pos_].number : last_line_;
  const char* missing = !agents ? "agents:" : !discount ? "discount:" : !values ? "values:" : !states ? "states:"
                      : !actions ? "actions:" : !observations ? "observations:" : nullptr;
  if (missing) {
    if (pos_ < lines_.size())
      fail(at, std::string("expected the preamble line '") + missing + "' before '" + lines_[pos_].text + "'");
    fail(at, std::string("missing '") + missing + "'");
  }
  if (!start) m_.start = Eigen::VectorXd::Constant(m_.states(), 1.0 / m_.states());
  try {
    ja_ = m_.joint_actions();
    jo_ = m_.joint_observations();
  } catch (const std::invalid_argument& e) {
    fail(at, e.what());
  }
  S_ = m_.states();
  if (static_cast<double>(ja_) * S_ * S_ > 5e7 || static_cast<double>(ja_) * S_ * jo_ > 5e7)
    fail(at, "the problem is too large for dense tables: |JA| |S|^2 = " +
                 std::to_string(static_cast<double>(ja_) * S_ * S_) + " and |JA| |S| |JO| = " +
                 std::to_string(static_cast<double>(ja_) * S_ * jo_) + " (at most 5e7 each)");
  m_.transition.assign(static_cast<std::size_t>(ja_), RowMatrix::Zero(S_, S_));
  m_.observation.assign(static_cast<std::size_t>(ja_), RowMatrix::Zero(S_, jo_));
  reward_sa_ = RowMatrix::Zero(ja_, S_);
  t_line_.assign(static_cast<std::size_t>(ja_) * static_cast<std::size_t>(S_), 0);
  o_line_ = t_line_;
}

void Parser::parse_agents(const Line& line, const std::string& rest) {
  const auto t = tokens(rest);
  if (t.size() == 1 && is_integer(t[0])) {
    const int n = std::atoi(t[0].c_str());
    if (n < 1 || t[0].size() > 6) fail(line.number, "expected at least 1 agent");
    for (int i = 0; i < n; ++i) m_.agent_names.push_back("agent" + std::to_string(i));
    return;
  }
  if (t.empty()) fail(line.number, "expected 'agents: N' or a list of agent names");
  check_names(line, t, "agent");
  m_.agent_names = t;
}

void Parser::check_names(const Line& line, const std::vector<std::string>& names, const char* what) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    const char c = names[i][0];
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'))
      fail(line.number, std::string("a ") + what + " name must start with a letter, found '" + names[i] + "'");
    if (names[i] == "*" || names[i] == "uniform" || names[i] == "identity")
      fail(line.number, std::string("'") + names[i] + "' is a keyword, not a " + what + " name");
    for (std::size_t k = 0; k < i; ++k)
      if (names[k] == names[i]) fail(line.number, std::string("duplicate ") + what + " name '" + names[i] + "'");
  }
}

std::vector<std::string> Parser::names_or_count(const Line& line, const std::string& rest, const char* prefix,
                                                const char* what) const {
  const auto t = tokens(rest);
  if (t.empty()) fail(line.number, std::string("expected a count or a list of ") + what);
  if (t.size() == 1 && is_integer(t[0])) {
    const long n = t[0].size() > 7 ? 0 : std::atol(t[0].c_str());
    if (n < 1) fail(line.number, std::string("expected at least 1 of ") + what + " (count in [1, 1e7))");
    std::vector<std::string> out;
    for (long i = 0; i < n; ++i) out.push_back(prefix + std::to_string(i));
    return out;
  }
  check_names(line, t, what);
  return t;
}

std::vector<std::vector<std::string>> Parser::per_agent(const Line& line, const std::string& rest, const char* prefix,
                                                        const char* what) {
  std::vector<std::vector<std::string>> out;
  const std::size_t n = m_.agent_names.size();
  if (!trim(rest).empty()) out.push_back(names_or_count(line, rest, prefix, what));
  while (out.size() < n) {
    if (pos_ >= lines_.size())
      fail(last_line_, std::string("expected the ") + what + " of agent " + std::to_string(out.size()) +
                           " (one line per agent)");
    const Line& l = lines_[pos_++];
    if (l.text.find(':') != std::string::npos)
      fail(l.number, std::string("expected the ") + what + " of agent " + std::to_string(out.size()) +
                         " (a count or names), found '" + l.text + "'");
    out.push_back(names_or_count(l, l.text, prefix, what));
  }
  return out;
}

// MADP's grammar (dpomdp.spirit, start_state): 'start:' then 'uniform', a probability matrix
// (rows of numbers, each after an end of line), a state name or a state index; or 'start
// include:' / 'start exclude:' then a list of state names and indices. Each form is accepted on
// the line of 'start' and on the next line (MADP's own dectiger.dpomdp writes 'start:' and
// 'uniform' below it); probabilities on the next line may go on over several lines.
void Parser::parse_start(const Line& line) {
  const std::string& t = line.text;
  const int S = m_.states();
  m_.start = Eigen::VectorXd::Zero(S);
  const bool include = starts_with(t, "start include:"), exclude = starts_with(t, "start exclude:");
  std::vector<std::string> list = tokens(t.substr(include || exclude ? 14 : 6));
  const Line* at = &line;  // the line the body is read from
  // The body on the next line: any line that is not the next section (sections have a ':').
  const auto next_is_body = [&] { return pos_ < lines_.size() && lines_[pos_].text.find(':') == std::string::npos; };
  const auto all_numbers = [](const std::vector<std::string>& v) {
    return !v.empty() && std::all_of(v.begin(), v.end(), [](const std::string& x) { return to_number(x).has_value(); });
  };
  if (list.empty()) {
    if (!next_is_body())
      fail(line.number, include || exclude ? "expected a list of states after 'start include:' / 'start exclude:'"
                                           : "expected 'uniform', a state, an index or " + std::to_string(S) +
                                                 " start probabilities after 'start:'");
    const std::vector<std::string> body = tokens(lines_[pos_].text);
    // Probabilities below 'start:' may take several lines (MADP's floats_matrix): read them
    // as numbers, unless the body is one state index with no numbers after it.
    const bool numbers_follow = pos_ + 1 < lines_.size() && all_numbers(tokens(lines_[pos_ + 1].text));
    const bool one_index = body.size() == 1 && is_integer(body[0]) && (S > 1 ? !numbers_follow : body[0] == "0");
    if (!include && !exclude && all_numbers(body) && !one_index) {
      const std::vector<double> v = read_numbers(line, static_cast<std::size_t>(S), "start probabilities");
      for (int s = 0; s < S; ++s) m_.start[s] = v[static_cast<std::size_t>(s)];
      check_distribution(line.number, m_.start.data(), S, "the start distribution");
      return;
    }
    at = &lines_[pos_++];
    list = body;
  }
  if (include || exclude) {
    std::vector<bool> in(static_cast<std::size_t>(S), !include);
    for (const auto& name : list) in[static_cast<std::size_t>(state_index(*at, name))] = include;
    const auto count = std::count(in.begin(), in.end(), true);
    if (count == 0) fail(at->number, "the start distribution excludes every state");
    for (int s = 0; s < S; ++s)
      if (in[static_cast<std::size_t>(s)]) m_.start[s] = 1.0 / static_cast<double>(count);
    return;
  }
  if (list.size() == 1 && list[0] == "uniform") {
    m_.start.setConstant(1.0 / S);
  } else if (list.size() == 1 && (!to_number(list[0]) || (is_integer(list[0]) && (S > 1 || list[0] == "0")))) {
    m_.start[state_index(*at, list[0])] = 1.0;  // a state name or index (with one state, 0 is its index)
  } else {
    if (list.size() != static_cast<std::size_t>(S))
      fail(at->number, "expected " + std::to_string(S) + " start probabilities, found " + std::to_string(list.size()) +
                           " values");
    for (int s = 0; s < S; ++s) {
      const auto p = to_number(list[static_cast<std::size_t>(s)]);
      if (!p) fail(at->number, "expected a probability, found '" + list[static_cast<std::size_t>(s)] + "'");
      m_.start[s] = *p;
    }
    check_distribution(at->number, m_.start.data(), S, "the start distribution");
  }
}

}  // namespace models::dpomdp::detail
