#include <bit>
#include <cmath>
#include <optional>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/learning_data.hpp"

#include "learning/dataset.hpp"
#include "tests/learning/synthetic.hpp"
#include "tests/test_temp_dir.hpp"

using namespace learning;
using learning::testing::synthetic_dataset;

namespace {

std::filesystem::path temp_file(const std::string& name) {
  return test_support::temp_path("dataset_" + name);
}

std::vector<std::string> read_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string join(const std::vector<std::string>& lines) {
  std::string t;
  for (const auto& l : lines) t += l + "\n";
  return t;
}

void replace_once(std::string& s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  s.replace(at, from.size(), to);
}

// Loading `text` fails with an engine::InputError at `line` whose message contains `needle`.
void rejects(const std::string& text, std::size_t line, const std::string& needle,
             const std::optional<std::string>& hash = std::nullopt) {
  const auto p = temp_file("bad.jsonl");
  write_text(p, text);
  try {
    load_dataset(p, hash);
  } catch (const engine::InputError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(e.line() == line);
    CHECK(e.file() == p.string());
    CHECK(what.find(p.string() + ":" + std::to_string(line)) == 0);
    CHECK(what.find(needle) != std::string::npos);
    std::filesystem::remove(p);
    return;
  }
  std::filesystem::remove(p);
  FAIL("accepted a bad file, expected an error at line " << line << " about " << needle);
}

}  // namespace

TEST_CASE("datasets round-trip exactly", "[dataset]") {
  Dataset d = synthetic_dataset({3, 5, 4, 7, 3, 0.5, 0.95, 17}, 25);
  d.header.seed = 18446744073709551615ULL;  // the largest seed survives too
  const auto p = temp_file("roundtrip.jsonl");
  save_dataset(d, p);
  CHECK(test_support::temporaries_in(p.parent_path()).empty());
  const Dataset back = load_dataset(p, std::string("synthetic-v1"));
  CHECK(back.header == d.header);
  CHECK(back.episodes == d.episodes);
  std::filesystem::remove(p);
}

TEST_CASE("doubles round-trip bit for bit through the dataset format", "[dataset]") {
  Dataset d;
  d.header.gamma = 0.1 + 0.2;  // 0.30000000000000004
  d.header.rho = 1.0 / 3.0;
  d.header.agents = {{"x", 2, 2}};
  engine::RandomStream s(3, {});
  engine::EpisodeLog e;
  double t = 0.0;
  for (int i = 0; i < 2000; ++i) {
    engine::Decision dec{t, 0, i % 2, (i / 2) % 2, 0.0};
    do {
      dec.probability = s.uniform01();
    } while (dec.probability == 0.0);
    if (i % 97 == 0) dec.probability = 1.0;
    e.decisions.push_back(dec);
    t += s.uniform01() * std::pow(10.0, s.uniform(-8.0, 3.0));
    // Rewards: random finite bit patterns, including subnormals and huge values.
    double v;
    do {
      const std::uint64_t bits = s();
      v = std::bit_cast<double>(bits);
    } while (!std::isfinite(v));
    // At most 2^900 in magnitude, so that the episode's rewards sum to a finite value (a
    // dataset whose rewards sum past the largest double is refused).
    int exponent = 0;
    const double mantissa = std::frexp(v, &exponent);
    v = std::ldexp(mantissa, std::min(exponent, 900));
    e.rewards.push_back({t, v});
  }
  e.rewards.push_back({t, 4.9406564584124654e-324});
  e.rewards.push_back({t, -1.7976931348623157e308});
  d.episodes = {e};
  const auto p = temp_file("doubles.jsonl");
  save_dataset(d, p);
  const Dataset back = load_dataset(p);
  REQUIRE(back.episodes.size() == 1);
  const auto& b = back.episodes[0];
  REQUIRE(b.decisions.size() == e.decisions.size());
  REQUIRE(b.rewards.size() == e.rewards.size());
  bool identical = std::bit_cast<std::uint64_t>(back.header.gamma) == std::bit_cast<std::uint64_t>(d.header.gamma) &&
                   back.header.rho == d.header.rho;
  for (std::size_t i = 0; i < e.decisions.size(); ++i)
    identical = identical && std::bit_cast<std::uint64_t>(b.decisions[i].time) == std::bit_cast<std::uint64_t>(e.decisions[i].time) &&
                std::bit_cast<std::uint64_t>(b.decisions[i].probability) ==
                    std::bit_cast<std::uint64_t>(e.decisions[i].probability);
  for (std::size_t i = 0; i < e.rewards.size(); ++i)
    identical = identical && std::bit_cast<std::uint64_t>(b.rewards[i].value) == std::bit_cast<std::uint64_t>(e.rewards[i].value) &&
                std::bit_cast<std::uint64_t>(b.rewards[i].time) == std::bit_cast<std::uint64_t>(e.rewards[i].time);
  CHECK(identical);
  std::filesystem::remove(p);
}

TEST_CASE("every kind of bad dataset file is rejected with its line number", "[dataset]") {
  Dataset d = synthetic_dataset({2, 3, 3, 3, 2, 0.5, 0.9, 4}, 4);
  // A controlled episode 2 (line 4) to corrupt.
  d.episodes[2].decisions = {{0.0, 0, 1, 2, 0.5}, {0.0, 1, 2, 0, 0.25}, {1.5, 0, 0, 1, 0.75}};
  d.episodes[2].rewards = {{1.5, 2.0}, {3.0, -1.0}};
  const auto p = temp_file("good.jsonl");
  save_dataset(d, p);
  const std::vector<std::string> good = read_lines(p);
  std::filesystem::remove(p);
  REQUIRE(good.size() == 5);
  const std::string& ep2 = good[3];
  REQUIRE(ep2.find("[1.5,0,0,1,0.75]") != std::string::npos);
  auto with_line = [&](std::size_t index, const std::string& from, const std::string& to) {
    std::vector<std::string> lines = good;
    replace_once(lines[index], from, to);
    return join(lines);
  };

  rejects(with_line(0, "\"version\":2", "\"version\":3"), 1, "version: expected a dataset format version this program reads (1 to 2), got 3");
  rejects(with_line(0, "\"version\":2", "\"version\":0"), 1, "version: expected a dataset format version this program reads (1 to 2), got 0");
  rejects(with_line(0, "\"format\":\"macdec-dataset\"", "\"format\":\"other\""), 1, ": format: expected \"macdec-dataset\" (not a dataset file?), got \"other\"");
  rejects(join(good), 1, "scenario.hash: expected the scenario hash \"another-hash\", got", std::string("another-hash"));
  rejects(with_line(0, "\"gamma\":0.9", "\"gamma\":1.5"), 1, "gamma");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,0,3,0.75]"), 4, "decisions[2][3]: macro-action 3 outside");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,3,1,0.75]"), 4, "decisions[2][2]: observation 3 outside");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,-1,1,0.75]"), 4, "decisions[2][2]: observation -1 outside");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,2,0,1,0.75]"), 4, "][1]: expected an integer in [0, 1], got 2");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,0,1,0.0]"), 4, "decisions[2][4]: behaviour probability 0.0 outside (0, 1]");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,0,1,1.25]"), 4, "outside (0, 1]");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,0,1.5,0.75]"), 4, "][3]: expected an integer in [-1, 100000000], got 1.5");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[1.5,0,0,1]"), 4, "]: expected an array of 5 items, got 4 items");
  rejects(with_line(3, "[1.5,0,0,1,0.75]", "[-0.5,0,0,1,0.75]"), 4, "goes backwards");
  rejects(with_line(3, "[0.0,0,1,2,0.5]", "[0.25,0,1,2,0.5]"), 4, "decisions[0][0]: the first decision is at time 0.25, not 0");
  rejects(with_line(3, "[0.0,1,2,0,0.25]", "[2.0,1,2,0,0.25]"), 4, "bad.jsonl:4: decisions[2][0]: time 1.5 goes backwards (previous 2");
  rejects(with_line(3, "[3.0,-1.0]", "[1.0,-1.0]"), 4, "rewards[1][0]: time 1.0 goes backwards (previous 1.5)");
  rejects(with_line(3, "\"episode\":2", "\"episode\":5"), 4, "episode: expected episode number 2 (in order), got 5");
  rejects(with_line(3, "\"rewards\"", "\"prizes\""), 4, ": prizes: unknown key (known keys: \"episode\", \"decisions\", \"rewards\")");
  {
    std::vector<std::string> lines = good;
    lines[3] = lines[3].substr(0, lines[3].size() / 2);  // a truncated record
    rejects(join(lines), 4, "not valid JSON");
    lines[3] = "this is not JSON";
    rejects(join(lines), 4, "not valid JSON");
    lines[3] = "";
    rejects(join(lines), 4, "empty line");
  }
  {
    std::string text = join(good);
    text.resize(text.size() - 10);  // the file ends in the middle of its last line
    rejects(text, 5, "not terminated");
  }
  {
    std::vector<std::string> lines = good;
    lines.pop_back();  // fewer episodes than announced
    rejects(join(lines), 5, "ends after 3 episodes");
  }
  rejects(with_line(0, "\"episodes\":4", "\"episodes\":3"), 5, "more episode records than the 3");
  rejects("", 1, "empty file");
  {
    const auto missing = temp_file("does_not_exist.jsonl");
    try {
      load_dataset(missing);
      FAIL("loaded a missing file");
    } catch (const engine::InputError& e) {
      CHECK(e.line() == 0);
      CHECK(std::string(e.what()).find(missing.string()) != std::string::npos);
    }
  }
}

TEST_CASE("saving refuses invalid datasets and leaves no file behind", "[dataset]") {
  Dataset d = synthetic_dataset({2, 3, 3, 3, 2, 0.5, 0.9, 4}, 3);
  d.episodes[1].decisions[2].probability = 0.0;
  const auto p = temp_file("invalid.jsonl");
  std::filesystem::remove(p);
  CHECK_THROWS_WITH(save_dataset(d, p), Catch::Contains("episode 1: decisions[2][4]: behaviour probability"));
  CHECK_FALSE(std::filesystem::exists(p));
  CHECK(test_support::temporaries_in(p.parent_path()).empty());
}

TEST_CASE("dataset format 2 carries the initiation sets; format 1 still loads and carries none", "[dataset]") {
  Dataset d = synthetic_dataset({2, 3, 3, 3, 2, 0.5, 0.9, 4}, 3);
  // Valid sets: for agent 0 every observation o allows macro-actions {o % 3, (o + 1) % 3}; agent 1 all.
  for (std::size_t n = 0; n < d.header.agents.size(); ++n) {
    auto& a = d.header.agents[n];
    a.valid.assign(static_cast<std::size_t>(a.observations * a.actions), n == 0 ? 0 : 1);
    if (n == 0)
      for (int o = 0; o < a.observations; ++o) {
        a.valid[static_cast<std::size_t>(o * a.actions + o % a.actions)] = 1;
        a.valid[static_cast<std::size_t>(o * a.actions + (o + 1) % a.actions)] = 1;
      }
  }
  // Agent 0's decisions must respect its sets: move each to the first valid macro-action.
  for (auto& e : d.episodes)
    for (auto& x : e.decisions)
      if (x.agent == 0) x.action = x.observation % 3;
  const auto p = temp_file("sets.jsonl");
  save_dataset(d, p);
  const Dataset back = load_dataset(p);
  CHECK(back.header.format_version == 2);
  REQUIRE(back.header.agents.size() == d.header.agents.size());
  for (std::size_t n = 0; n < d.header.agents.size(); ++n) CHECK(back.header.agents[n].valid == d.header.agents[n].valid);
  const std::vector<std::string> lines = read_lines(p);
  CHECK(lines[0].find("\"valid\":[[0,1],[1,2],[0,2]]") != std::string::npos);

  // A decision outside its initiation set, a repeated or out-of-range entry, an empty set: refused.
  auto with_line = [&](std::size_t index, const std::string& from, const std::string& to) {
    std::vector<std::string> l = lines;
    replace_once(l[index], from, to);
    return join(l);
  };
  rejects(with_line(0, "[[0,1],[1,2],[0,2]]", "[[0,0],[1,2],[0,2]]"), 1, "agents[0].valid[0][1]: expected distinct macro-actions, got 0 twice");
  rejects(with_line(0, "[[0,1],[1,2],[0,2]]", "[[0,7],[1,2],[0,2]]"), 1, "agents[0].valid[0][1]: expected an integer in [0, ");
  rejects(with_line(0, "[[0,1],[1,2],[0,2]]", "[[],[1,2],[0,2]]"), 1, "agents[0].valid[0]: expected a non-empty array, got 0 items");
  rejects(with_line(0, "[[0,1],[1,2],[0,2]]", "[[0,1],[1,2]]"), 1, "agents[0].valid: expected an array of 3 items, got 2 items");
  rejects(with_line(0, "[[0,1],[1,2],[0,2]]", "[[1,2],[0,2],[0,1]]"), 2,
          "decisions[0][3]: macro-action 1 is not in the initiation set of observation 1");

  // Version 1: the same file without sets loads, and says it carries none; with sets it is refused.
  Dataset old = d;
  old.header.format_version = 1;
  for (auto& a : old.header.agents) a.valid.clear();
  save_dataset(old, p);
  const Dataset v1 = load_dataset(p);
  CHECK(v1.header.format_version == 1);
  for (const auto& a : v1.header.agents) CHECK_FALSE(a.has_valid_sets());
  CHECK_FALSE(prepare(v1).has_valid_sets());
  CHECK(prepare(back).has_valid_sets());
  rejects(with_line(0, "\"version\":2", "\"version\":1"), 1, "agents[0].valid: unknown key");
  std::filesystem::remove(p);
}
