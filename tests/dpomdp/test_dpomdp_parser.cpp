// The .dpomdp parser: every syntax form on tests/dpomdp/data/forms.dpomdp (values checked by
// hand), the problem files of configs/problems, gzip, and malformed input refused with the file
// and the line.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "tests/dpomdp/dpomdp_test_paths.hpp"
#include "tests/test_temp_dir.hpp"

#include "engine/io/text_file.hpp"
#include "models/dpomdp/dpomdp_model.hpp"

using models::dpomdp::load_dpomdp;
using models::dpomdp::Model;
using models::dpomdp::parse_dpomdp;
using engine::InputError;

using dpomdp_test::kData;
using dpomdp_test::kProblems;

namespace {

// A valid two-agent preamble (2 states a b, 2 actions each, 1 observation each), 9 lines.
const std::string kPreamble =
    "agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart: uniform\nactions:\n2\n2\nobservations:\n1\n1\n";
const std::string kBody = "T: * :\nidentity\nO: * :\nuniform\nR: * : * : * : * : 1\n";

// Parses `text` and expects an engine::InputError at `line` whose message contains `what`.
void refused(const std::string& text, std::size_t line, const std::string& what) {
  INFO(text);
  try {
    parse_dpomdp(text, "mem.dpomdp");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.file() == "mem.dpomdp");
    CHECK(e.line() == line);
    CHECK_THAT(e.what(), Catch::Contains(what));
    CHECK_THAT(e.what(), Catch::StartsWith(line > 0 ? "mem.dpomdp:" + std::to_string(line) + ": " : std::string("mem.dpomdp: ")));
  }
}

}  // namespace

TEST_CASE("every syntax form, checked entry by entry", "[dpomdp][parser]") {
  const Model m = load_dpomdp(kData + "forms.dpomdp");
  CHECK(m.name == "forms");
  CHECK(m.agent_names == std::vector<std::string>{"alice", "bob"});
  CHECK(m.discount == 0.95);
  CHECK(m.costs);
  CHECK(m.states() == 3);
  CHECK(m.start[0] == 0.2);
  CHECK(m.start[1] == 0.3);
  CHECK(m.start[2] == 0.5);
  CHECK(m.actions(0) == 2);
  CHECK(m.action_names[1] == std::vector<std::string>{"x", "y", "z"});
  CHECK(m.observation_names[0] == std::vector<std::string>{"hot", "cold"});
  CHECK(m.observations(1) == 1);
  REQUIRE(m.joint_actions() == 6);
  REQUIRE(m.joint_observations() == 2);
  // Joint index order: the last agent's component changes fastest.
  const int c13[] = {1, 0};
  CHECK(m.joint_action(std::span<const int>(c13)) == 3);
  int split[2];
  m.split_joint_action(5, split);
  CHECK((split[0] == 1 && split[1] == 2));

  // T: the matrix of (0, x); identity for (1, *); the row T: 5 : 2; single entries T: * y : 1.
  CHECK(m.transition[0](0, 0) == 0.5);
  CHECK(m.transition[0](2, 2) == 0.5);
  CHECK(m.transition[0](1, 1) == 1.0);
  CHECK(m.transition[3](0, 0) == 1.0);
  CHECK(m.transition[3](0, 1) == 0.0);
  CHECK(m.transition[5](2, 0) == 0.1);
  CHECK(m.transition[5](2, 2) == 0.7);
  CHECK(m.transition[5](1, 1) == 1.0);
  for (int ja : {1, 4}) {
    CHECK(m.transition[static_cast<std::size_t>(ja)](1, 0) == 0.25);
    CHECK(m.transition[static_cast<std::size_t>(ja)](1, 1) == 0.0);
    CHECK(m.transition[static_cast<std::size_t>(ja)](1, 2) == 0.75);
  }
  CHECK(m.transition[1](0, 1) == Approx(1.0 / 3).epsilon(1e-15));
  CHECK(m.transition[4](0, 0) == 1.0);  // identity elsewhere
  // A later entry overrides an earlier one: row 0 of (0, z) is uniform again.
  CHECK(m.transition[2](0, 2) == Approx(1.0 / 3).epsilon(1e-15));

  // O: a row for all s' of (0, x); single entries with a wildcard component; the matrix of (1, x).
  for (int s = 0; s < 3; ++s) CHECK(m.observation[0](s, 1) == 0.7);
  CHECK(m.observation[2](1, 0) == 0.4);
  CHECK(m.observation[2](1, 1) == 0.6);
  CHECK(m.observation[2](0, 0) == 0.5);
  CHECK(m.observation[3](0, 0) == 0.0);
  CHECK(m.observation[3](1, 0) == 1.0);
  CHECK(m.observation[3](2, 1) == 0.5);

  // R (costs, negated): single entries with override, a row over jo, a matrix over s' x jo.
  REQUIRE_FALSE(m.reward_full.empty());
  CHECK(m.reward(3, 0) == -6.0);
  CHECK(m.reward(3, 1) == -1.0);
  CHECK(m.reward(1, 2) == Approx(-5.0 / 3).epsilon(1e-14));
  CHECK(m.reward(5, 1) == -2.0);
  CHECK(m.reward(5, 0) == -1.0);
  CHECK(m.step_reward(1, 2, 1, 1) == -4.0);
  CHECK(m.step_reward(1, 2, 1, 0) == -2.0);
  CHECK(m.step_reward(1, 2, 0, 0) == -1.0);
  CHECK(m.step_reward(5, 1, 2, 0) == -3.0);
}

TEST_CASE("gzipped files read like the plain ones", "[dpomdp][parser]") {
  const Model plain = load_dpomdp(kData + "forms.dpomdp");
  const Model gz = load_dpomdp(kData + "forms.dpomdp.gz");
  CHECK(gz.name == "forms");
  CHECK(gz.hash == plain.hash);
  CHECK(gz.reward == plain.reward);
  CHECK(gz.reward_full == plain.reward_full);
  for (int a = 0; a < 6; ++a) {
    CHECK(gz.transition[static_cast<std::size_t>(a)] == plain.transition[static_cast<std::size_t>(a)]);
    CHECK(gz.observation[static_cast<std::size_t>(a)] == plain.observation[static_cast<std::size_t>(a)]);
  }
  const Model tiger = load_dpomdp(kData + "dectiger.dpomdp.gz");
  CHECK(tiger.hash == load_dpomdp(kProblems + "dectiger.dpomdp").hash);
}

TEST_CASE("the problem files of configs/problems", "[dpomdp][parser]") {
  const Model t = load_dpomdp(kProblems + "dectiger.dpomdp");
  REQUIRE(t.joint_actions() == 9);
  CHECK(t.reward(0, 0) == -2.0);                  // listen listen
  CHECK(t.reward(1 * 3 + 1, 1) == 20.0);          // open-left open-left, tiger right
  CHECK(t.reward(0 * 3 + 1, 0) == -101.0);        // listen open-left, tiger left
  CHECK(t.reward(1 * 3 + 2, 0) == -100.0);        // open-left open-right
  CHECK(t.observation[0](0, 0) == 0.7225);        // hear-left hear-left | tiger-left
  CHECK(t.observation[4](0, 3) == 0.25);          // after opening: uniform
  CHECK(t.transition[0](1, 1) == 1.0);
  CHECK(t.transition[8](1, 0) == 0.5);
  CHECK(t.reward_full.empty());
  const Model b = load_dpomdp(kProblems + "broadcast.dpomdp");
  CHECK(b.states() == 4);
  CHECK(b.start[3] == 1.0);
  CHECK(b.reward(1, 2) == 1.0);  // send wait with agent 0's buffer full
  CHECK(b.reward(0, 3) == 0.0);  // collision
  const Model g = load_dpomdp(kProblems + "meeting2x2.dpomdp");
  CHECK(g.states() == 16);
  CHECK(g.joint_actions() == 25);
  CHECK(g.start[3] == 1.0);        // nw-se
  CHECK(g.reward(0, 5) == 1.0);    // ne-ne
  CHECK(g.reward(0, 1) == 0.0);
}

TEST_CASE("start distributions in all their forms", "[dpomdp][parser]") {
  auto start_of = [](const std::string& start_line) {
    const std::string text = "agents: 1\ndiscount: 1\nvalues: reward\nstates: p q r s\n" + start_line +
                             "actions:\n1\nobservations:\n1\nT: * :\nidentity\nO: * :\nuniform\n";
    return parse_dpomdp(text, "mem.dpomdp").start;
  };
  Eigen::VectorXd e(4);
  e << 0.25, 0.25, 0.25, 0.25;
  CHECK(start_of("start: uniform\n") == e);
  CHECK(start_of("") == e);  // no start line: uniform
  e << 0, 0, 1, 0;
  CHECK(start_of("start: r\n") == e);
  CHECK(start_of("start: 2\n") == e);
  e << 0.5, 0, 0, 0.5;
  CHECK(start_of("start include: p s\n") == e);
  CHECK(start_of("start include: 0 3\n") == e);
  CHECK(start_of("start exclude: q 2\n") == e);
  e << 0.1, 0.2, 0.3, 0.4;
  CHECK(start_of("start: 0.1 0.2 0.3 0.4\n") == e);
  CHECK(start_of("start:\n0.1 0.2\n0.3 0.4\n") == e);
}

// MADP's grammar (start_state in its dpomdp.spirit) puts the keyword, matrix, state or list after
// an end of line as well: every form on the next line gives what it gives on the line of 'start'.
TEST_CASE("start distributions in every form on the next line", "[dpomdp][parser]") {
  auto start_of = [](const std::string& start_lines, const char* states = "p q r s") {
    const std::string text = std::string("agents: 1\ndiscount: 1\nvalues: reward\nstates: ") + states + "\n" +
                             start_lines + "actions:\n1\nobservations:\n1\nT: * :\nidentity\nO: * :\nuniform\n";
    return parse_dpomdp(text, "mem.dpomdp").start;
  };
  Eigen::VectorXd e(4);
  e << 0.25, 0.25, 0.25, 0.25;
  CHECK(start_of("start:\nuniform\n") == e);
  e << 0, 0, 1, 0;
  CHECK(start_of("start:\nr\n") == e);   // a state name
  CHECK(start_of("start:\n2\n") == e);   // an index
  e << 0.5, 0, 0, 0.5;
  CHECK(start_of("start include:\np s\n") == e);
  CHECK(start_of("start include:\n0 s\n") == e);
  CHECK(start_of("start exclude:\nq 2\n") == e);
  e << 0.1, 0.2, 0.3, 0.4;
  CHECK(start_of("start:\n0.1 0.2 0.3 0.4\n") == e);
  CHECK(start_of("start:\n0.1\n0.2\n0.3\n0.4\n") == e);  // one row per line
  e << 0, 1, 0, 0;
  CHECK(start_of("start:\n0\n1\n0\n0\n") == e);  // integers on several lines are probabilities, not an index
  // One state: its index 0 and the probability 1 mean the same, on either line.
  Eigen::VectorXd one(1);
  one << 1.0;
  for (const char* form : {"start: 0\n", "start:\n0\n", "start: 1\n", "start:\n1\n", "start:\nonly\n"})
    CHECK(start_of(form, "only") == one);
  // Errors name the line the body is on.
  const std::string pre = "agents: 1\ndiscount: 1\nvalues: reward\nstates: p q\n";
  refused(pre + "start:\nactions:\n1\n", 5, "expected 'uniform', a state, an index or 2 start probabilities after 'start:'");
  refused(pre + "start include:\nactions:\n1\n", 5, "expected a list of states after 'start include:'");
  refused(pre + "start:\nz\nactions:\n1\n", 6, "unknown state 'z'");
  refused(pre + "start:\n0.5 0.6\nactions:\n1\n", 5, "the start distribution sums to 1.1");
  refused(pre + "start exclude:\np 1\nactions:\n1\n", 6, "excludes every state");
  refused(pre + "start:\nuniform p\nactions:\n1\n", 6, "expected a probability, found 'uniform'");
}

// MADP's own dectiger.dpomdp writes 'start:' and 'uniform' on the next line: the committed
// Dec-Tiger with that layout is the same problem.
TEST_CASE("Dec-Tiger with 'start:' and 'uniform' on two lines, as MADP writes it", "[dpomdp][parser]") {
  const Model a = load_dpomdp(kProblems + "dectiger.dpomdp");
  std::string text = engine::read_text_file(kProblems + "dectiger.dpomdp");
  const auto at = text.find("start: uniform\n");
  REQUIRE(at != std::string::npos);
  text.replace(at, 15, "start:\nuniform\n");
  const Model b = parse_dpomdp(text, "dectiger.dpomdp");
  CHECK(b.start == a.start);
  CHECK(b.states() == 2);
  CHECK(b.joint_actions() == a.joint_actions());
  for (std::size_t ja = 0; ja < a.transition.size(); ++ja) {
    CHECK(b.transition[ja] == a.transition[ja]);
    CHECK(b.observation[ja] == a.observation[ja]);
  }
  CHECK(b.reward == a.reward);
}

TEST_CASE("agents by name, counts, joint indices and one-line keyword forms", "[dpomdp][parser]") {
  const std::string text =
      "agents: left right\ndiscount: 0.5\nvalues: reward\nstates: 2\nstart: 1 0\nactions:\nup down\n3\n"
      "observations:\n2\nseen unseen\n"
      "T: * : uniform\nT: 5 : 0 : 0 : 1\nT: 5 : 0 : 1 : 0\n"
      "O: * : 1 : uniform\nO: * : 0 :\n1 0 0 0\n"
      "R: down * : * : * : 1 unseen : 7\n";
  const Model m = parse_dpomdp(text, "mem.dpomdp");
  CHECK(m.agent_names == std::vector<std::string>{"left", "right"});
  CHECK(m.actions(1) == 3);
  CHECK(m.transition[5](0, 0) == 1.0);  // joint index 5 = (down, 2)
  CHECK(m.transition[4](0, 0) == 0.5);
  CHECK(m.observation[2](1, 3) == 0.25);
  CHECK(m.observation[2](0, 0) == 1.0);
  // R depends on the joint observation: expected over O(. | ja, s').
  CHECK(m.step_reward(3, 0, 0, 3) == 7.0);
  CHECK(m.step_reward(3, 0, 0, 2) == 0.0);
  // Joint action 3: s' uniform; s' = 0 gives joint observation 0 surely, s' = 1 gives 3 w.p. 1/4.
  CHECK(m.reward(3, 0) == Approx(0.5 * 0.25 * 7.0).epsilon(1e-15));
  CHECK(m.reward(3, 1) == Approx(0.5 * 0.25 * 7.0).epsilon(1e-15));
  CHECK(m.reward(5, 0) == 0.0);  // s' = 0 surely, then joint observation 0
}

TEST_CASE("malformed files are refused with the file, the line and what was expected", "[dpomdp][parser]") {
  // Lines of kPreamble: 1 agents .. 11 (second observation line); the body starts at line 12.
  refused(kPreamble + "T: * :\nidentity\nT: 0 1 : a :\n0.5 0.4\nO: * :\nuniform\n", 14, "sums to 0.9");
  refused(kPreamble + "T: * :\nidentity\nO: * :\nuniform\nR: 0 9 : * : * : * : 1\n", 16, "action index 9 of agent 1");
  refused(kPreamble + "T: jump 0 : * : * : 0\n", 12, "unknown action 'jump' of agent 0");
  refused(kPreamble + "T: 0 0 0 : * : * : 0\n", 12, "expected 2 action components");
  refused(kPreamble + "T: 7 : * : * : 0\n", 12, "joint action index 7 outside [0, 4)");
  refused(kPreamble + "T: * : a : b : 1.5\n", 12, "probability in [0, 1]");
  refused(kPreamble + "T: * : c : b : 1\n", 12, "unknown state 'c'");
  refused(kPreamble + "T: * :\n1 0\n0\nO: * :\nuniform\n", 15, "expected 1 more numbers");
  refused(kPreamble + "T: * :\n1 0 0 1 0\n", 13, "too many numbers");
  refused(kPreamble + "T: * :\nidentity\nX: 1\n", 14, "expected a T:, O: or R: entry");
  refused(kPreamble + "T: * :\nidentity\nO: * :\nuniform\nR: * : * : * : * : abc\n", 16, "expected a reward value");
  refused(kPreamble + "T: * :\nidentity\nR: * : * : * : * : 1\n", 14, "O(. | joint action 0 (0 0), state a as end state) is never specified");
  refused(kPreamble + "T: * : a :\nidentity\n", 13, "or 'uniform', found 'identity'");
  refused(kPreamble + "T: * :\nidentity\nO: * :\nuniform\nR: * : * :\n1\n", 17, "(entry at line 16), found 1");
  refused("agents: 2\ndiscount: 1.5\n", 2, "discount: G");
  refused("agents: 2\ndiscount: 1\nvalues: money\n", 3, "values: reward");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart: 0.5 0.6\n", 5, "the start distribution sums to 1.1");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart: c\n", 5, "unknown state 'c'");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: a a\n", 4, "duplicate states name 'a'");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nactions:\n2\nT: * :\n", 7, "expected the actions of agent 1");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nT: * :\nidentity\n", 5, "expected the preamble line 'actions:'");
  refused("agents: 2\nagents: 2\n", 2, "a second 'agents:' line");
  refused("agents: 2\ndiscount: 1\nvalues: reward\nstates: 5000\nactions:\n3\n3\nobservations:\n1\n1\nT: * :\n", 11,
          "too large for dense tables");
  refused(kPreamble + kBody + "states: 3\n", 17, "expected a T:, O: or R: entry");
  // The same text parses when it is valid (the helpers above are not what fails).
  CHECK_NOTHROW(parse_dpomdp(kPreamble + kBody, "mem.dpomdp"));
}

TEST_CASE("file errors name the file", "[dpomdp][parser]") {
  try {
    load_dpomdp(kData + "bad_row.dpomdp");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.line() == 14);
    CHECK_THAT(e.what(), Catch::StartsWith(kData + "bad_row.dpomdp:14: T(. | joint action 1 (0 1), state a)"));
  }
  try {
    load_dpomdp(kData + "missing.dpomdp");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.line() == 0);
    CHECK_THAT(e.what(), Catch::Contains("missing.dpomdp: cannot open"));
  }
  // A plain file named .gz is not gzip: zlib reads it transparently, so corrupt gzip is made here.
  const auto bad = test_support::fresh_temp_dir("gz") / "bad.dpomdp.gz";
  {
    std::FILE* f = std::fopen(bad.c_str(), "wb");
    const unsigned char bytes[] = {0x1f, 0x8b, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x02, 0x03, 0x4b, 0x4c};
    std::fwrite(bytes, 1, sizeof bytes, f);
    std::fclose(f);
  }
  CHECK_THROWS_AS(load_dpomdp(bad), InputError);
  std::filesystem::remove(bad);
}
