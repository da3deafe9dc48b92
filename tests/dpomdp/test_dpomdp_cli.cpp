// The Dec-POMDP commands end to end: collect, learn, evaluate, dpomdp-sweep, and their errors.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/dpomdp/dpomdp_test_paths.hpp"
#include "tests/run_macdec.hpp"
#include "tests/test_temp_dir.hpp"

namespace fs = std::filesystem;

using dpomdp_test::kData;
using dpomdp_test::kProblems;

namespace {

// No shell: the arguments are split at spaces and passed as a vector.
int macdec(const std::string& args, const fs::path& out, const fs::path& err) {
  return test_support::run_macdec(args, out, err);
}
using test_support::read_text;

}  // namespace

TEST_CASE("collect, learn and evaluate on a .dpomdp problem", "[dpomdp][cli]") {
  const auto base = test_support::fresh_temp_dir("dpomdp_cli");
  const auto out = base / "out.txt", err = base / "err.txt";
  const std::string tiger = kProblems + "dectiger.dpomdp";
  const std::string train = (base / "train.jsonl").string(), test = (base / "test.jsonl").string();
  const std::string ctrl = (base / "c.json").string();

  REQUIRE(macdec("collect --problem " + tiger + " --horizon 3 -K 300 --seed 1 --out " + train, out, err) == 0);
  REQUIRE(macdec("collect --problem " + tiger + " --horizon 3 -K 300 --seed 2 --out " + test, out, err) == 0);
  REQUIRE(macdec("learn --train " + train + " --algo poem --Q 1 --threads 1 --out " + ctrl, out, err) == 0);
  REQUIRE(macdec("evaluate --problem " + tiger + " --horizon 3 --controller " + ctrl + " --data " + test +
                     " --onpolicy-episodes 3000",
                 out, err) == 0);
  const auto j = nlohmann::json::parse(read_text(out));
  CHECK(j["exact"]["horizon"] == 3);
  CHECK(j["exact"]["discount"] == 0.9);
  const double exact = j["exact"]["value"];
  const double mean = j["on_policy"]["mean"], se = j["on_policy"]["se"];
  CHECK(std::abs(mean - exact) < 3.0 * se + 1e-12);
  CHECK(j["off_policy"]["episodes"] == 300);
  CHECK(j["off_policy"]["ess"].get<double>() >= 1.0);
  CHECK(j["off_policy"]["value"].get<double>() ==
        Approx(j["off_policy"]["value_dataset_time"].get<double>() / 0.9).epsilon(1e-12));

  // Infinite horizon and --discount.
  REQUIRE(macdec("evaluate --problem " + tiger + " --horizon 0 --discount 0.5 --controller " + ctrl +
                     " --onpolicy-episodes 0",
                 out, err) == 0);
  const auto k = nlohmann::json::parse(read_text(out));
  CHECK(k["exact"]["horizon"] == 0);
  CHECK(k["exact"]["discount"] == 0.5);
  CHECK_FALSE(k.contains("on_policy"));

  // A learner that simulates, with the problem's simulator: rowsearch from the frequency baseline
  // never loses exact value against it here (the search validates on 1000 common seeds), and
  // the learn log counts its simulated episodes.
  const std::string freq = (base / "freq.json").string(), rows = (base / "rows.json").string();
  REQUIRE(macdec("learn --train " + train + " --algo frequency --out " + freq, out, err) == 0);
  REQUIRE(macdec("learn --train " + train + " --algo rowsearch --problem " + tiger + " --horizon 3 --threads 2 --out " +
                     rows,
                 out, err) == 0);
  CHECK(nlohmann::json::parse(read_text(base / "rows.json.log.json"))["simulated_episodes"].get<int>() > 0);
  auto exact_of = [&](const std::string& c) {
    REQUIRE(macdec("evaluate --problem " + tiger + " --horizon 3 --controller " + c + " --onpolicy-episodes 0", out,
                   err) == 0);
    return nlohmann::json::parse(read_text(out))["exact"]["value"].get<double>();
  };
  CHECK(exact_of(rows) >= exact_of(freq) - 1e-9);
  CHECK(macdec("learn --train " + train + " --algo rowsearch --out " + rows, out, err) == 2);
  CHECK_THAT(read_text(err), Catch::Contains("it needs --scenario (or --problem with --horizon)"));
  CHECK(macdec("learn --train " + train + " --algo rowsearch --problem " + tiger + " --out " + rows, out, err) == 2);
  CHECK_THAT(read_text(err), Catch::Contains("--problem and --horizon go together"));
  CHECK(macdec("learn --train " + train + " --algo rowsearch --problem " + kProblems + "broadcast.dpomdp --horizon 3 --out " +
                   rows,
               out, err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("was collected on problem"));

  // The learned controller as the behaviour policy's controller, from a gzipped problem file.
  REQUIRE(macdec("collect --problem " + kData + "dectiger.dpomdp.gz --horizon 3 --policy mixed --controller " + ctrl +
                     " --mix 0.5 -K 20 --seed 4 --out " + (base / "mixed.jsonl").string(),
                 out, err) == 0);
  CHECK_THAT(read_text(base / "mixed.jsonl"), Catch::Contains("dpomdp mixed controller-uniform"));

  // Errors: usage (2), bad files and mismatches (1), with the file and the line.
  CHECK(macdec("evaluate --problem " + tiger + " --horizon 0 --discount 1 --controller " + ctrl, out, err) == 2);
  CHECK_THAT(read_text(err), Catch::Contains("needs a discount < 1"));
  CHECK(macdec("collect --problem " + tiger + " --horizon 3 --policy mixed -K 2 --out x.jsonl", out, err) == 2);
  CHECK_THAT(read_text(err), Catch::Contains("--policy mixed needs --controller C and --mix E"));
  CHECK(macdec("collect --problem " + kData + "bad_row.dpomdp --horizon 3 -K 2 --out " + (base / "x.jsonl").string(), out,
               err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("bad_row.dpomdp:14: T(. | joint action 1 (0 1), state a)"));
  CHECK_FALSE(fs::exists(base / "x.jsonl"));
  CHECK(macdec("evaluate --problem " + kProblems + "broadcast.dpomdp --horizon 3 --controller " + ctrl, out, err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("does not fit"));
  CHECK(macdec("evaluate --problem " + tiger + " --horizon 3 --controller " + ctrl + " --data " + train +
                   " --discount 0.8",
               out, err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("was collected with discount 0.9"));
  CHECK(macdec("collect --problem " + tiger + " --horizon 0 -K 2 --out x.jsonl", out, err) == 2);
}

TEST_CASE("dpomdp-sweep on a tiny config", "[dpomdp][cli]") {
  const auto base = test_support::fresh_temp_dir("dpomdp_sweep");
  const auto out = base / "out.txt", err = base / "err.txt";
  nlohmann::json config = {
      {"name", "tiny"},
      {"problems", {{{"name", "dectiger"}, {"file", kProblems + "dectiger.dpomdp"}, {"discount", 0.9}, {"horizon", 2},
                     {"references", {{{"nodes", 1}, {"value", -20.0}, {"source", "always listen, closed form"}}}}}}},
      {"Q", {1}},
      {"K", {20, 40}},
      {"M", {1, 2}},
      {"repetitions", 3},
      {"seed", 5},
      {"evaluation", {{"eval_min", 10}, {"eval_fraction", 0.25}, {"test_episodes", 50}}},
      {"poem", {{"max_iterations", 20}}},
      {"isem", {{"t_max", 2}}}};
  std::ofstream(base / "tiny.json") << config.dump(2);
  REQUIRE(macdec("dpomdp-sweep " + (base / "tiny.json").string() + " --output-dir " + (base / "res").string(), out,
                 err) == 0);
  for (const char* f : {"records.jsonl", "summary.csv", "summary.json", "claims.md", "report.md", "config.json"})
    CHECK(fs::exists(base / "res" / f));
  std::ifstream records(base / "res" / "records.jsonl");
  int lines = 0;
  for (std::string line; std::getline(records, line);) {
    const auto r = nlohmann::json::parse(line);
    CHECK(std::isfinite(r["exact_infinite"].get<double>()));
    ++lines;
  }
  CHECK(lines == 2 * 2 * 3);
  CHECK_THAT(read_text(base / "res" / "claims.md"), Catch::Contains("## Tally"));
  CHECK_THAT(read_text(base / "res" / "report.md"), Catch::Contains("always listen, closed form"));

  config["M"] = {2, 4};
  std::ofstream(base / "bad.json") << config.dump(2);
  CHECK(macdec("dpomdp-sweep " + (base / "bad.json").string(), out, err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("bad.json: M"));
  config["M"] = {1};
  config["bogus"] = 1;
  std::ofstream(base / "bad.json") << config.dump(2);
  CHECK(macdec("dpomdp-sweep " + (base / "bad.json").string(), out, err) == 1);
  CHECK_THAT(read_text(err), Catch::Contains("bogus"));
}

TEST_CASE("dpomdp-sweep takes learners from the registry, each with its own sections", "[dpomdp][cli]") {
  const auto base = test_support::fresh_temp_dir("dpomdp_sweep_learners");
  const auto out = base / "out.txt", err = base / "err.txt";
  nlohmann::json config = {
      {"name", "learners"},
      {"problems", {{{"name", "dectiger"}, {"file", kProblems + "dectiger.dpomdp"}, {"discount", 0.9}, {"horizon", 3}}}},
      {"Q", {1, 2}},
      {"K", {30}},
      {"M", {1}},
      {"learners", {"rowsearch", "frequency"}},
      {"repetitions", 2},
      {"seed", 5},
      {"evaluation", {{"eval_min", 10}, {"eval_fraction", 0.25}, {"test_episodes", 40}}},
      {"poem", {{"max_iterations", 10}}},
      {"rowsearch", {{"rounds", 2}, {"screen_episodes", 40}, {"validation_episodes", 60}}}};
  std::ofstream(base / "l.json") << config.dump(2);
  REQUIRE(macdec("dpomdp-sweep " + (base / "l.json").string() + " --output-dir " + (base / "res").string(), out, err) ==
          0);
  // Per repetition: |Q| = 1 has PoEM, then the others in the registry's order (frequency before
  // rowsearch, whatever the config's order); |Q| = 2 only PoEM (neither learns nodes).
  std::vector<std::string> order;
  std::ifstream records(base / "res" / "records.jsonl");
  for (std::string line; std::getline(records, line);) {
    const auto r = nlohmann::json::parse(line);
    order.push_back(r["algorithm"].get<std::string>() + "/" + std::to_string(r["Q"].get<int>()));
    // Only a learner that simulates records its simulated episodes, at least one round's screening.
    CHECK(r.contains("simulated_episodes") == (r["algorithm"] == "rowsearch"));
    if (r["algorithm"] == "rowsearch") CHECK(r["simulated_episodes"].get<int>() >= 40 + 60);
    CHECK(std::isfinite(r["exact_infinite"].get<double>()));
  }
  const std::vector<std::string> expected{"poem/1", "frequency/1", "rowsearch/1", "poem/2"};
  std::vector<std::string> twice = expected;
  twice.insert(twice.end(), expected.begin(), expected.end());
  CHECK(order == twice);
  CHECK_THAT(read_text(base / "res" / "claims.md"), Catch::Contains("C4"));
  CHECK_THAT(read_text(base / "res" / "report.md"), Catch::Contains("row search (beyond the paper) [simulated episodes"));
  // --reports-only accepts the records with the new learners.
  REQUIRE(macdec("dpomdp-sweep " + (base / "l.json").string() + " --output-dir " + (base / "res").string() +
                     " --reports-only",
                 out, err) == 0);

  auto refused = [&](nlohmann::json bad, const std::string& message) {
    std::ofstream(base / "bad.json") << bad.dump(2);
    CHECK(macdec("dpomdp-sweep " + (base / "bad.json").string(), out, err) == 1);
    CHECK_THAT(read_text(err), Catch::Contains("bad.json") && Catch::Contains(message));
  };
  nlohmann::json bad = config;
  bad["learners"] = {"poem"};
  refused(bad, "learners[0]: expected one of");
  bad["learners"] = {"frequency", "frequency"};
  refused(bad, "named twice");
  bad["learners"] = {"frequency"};  // the rowsearch section is left: read by no named learner
  refused(bad, "\"rowsearch\" is read by \"rowsearch\"");
  bad = config;
  bad["rowsearch"]["rounds"] = 0;
  refused(bad, "rowsearch.rounds");
}

TEST_CASE("dpomdp-optimum prints the exhaustive optimum and refuses a search too large", "[dpomdp][cli]") {
  const auto base = test_support::fresh_temp_dir("dpomdp_optimum");
  const auto out = base / "out.txt", err = base / "err.txt";
  REQUIRE(macdec("dpomdp-optimum --problem " + kProblems + "broadcast.dpomdp --horizon 3 --discount 1", out, err) == 0);
  const auto j = nlohmann::json::parse(read_text(out));
  CHECK(j.at("optimum").at("value").get<double>() == Approx(2.99).margin(1e-12));  // the literature's optimum
  CHECK(j.at("optimum").at("horizon") == 3);
  CHECK(j.at("policies_enumerated") == 128);
  CHECK(j.at("policy_trees").size() == 2u);
  CHECK(j.at("policy_trees").at(0).size() == 7u);  // 1 + 2 + 4 histories
  CHECK(macdec("dpomdp-optimum --problem " + kProblems + "dectiger.dpomdp --horizon 4 --max-policies 1000", out, err) != 0);
  CHECK_THAT(read_text(err), Catch::Matchers::Contains("14348907 policies") && Catch::Matchers::Contains("--max-policies"));
  CHECK(macdec("dpomdp-optimum --problem " + kProblems + "dectiger.dpomdp --horizon 0", out, err) != 0);
  CHECK_THAT(read_text(err), Catch::Matchers::Contains("--horizon"));
}

TEST_CASE("dpomdp-sweep --reports-only redraws the committed reports from their records, byte for byte", "[dpomdp][cli]") {
  // The committed results/dpomdp, copied: its summary, estimators, claims and report come back
  // unchanged from records.jsonl alone (no cell is run), and a damaged folder is refused.
  const auto base = test_support::fresh_temp_dir("dpomdp_reports_only");
  const fs::path committed = fs::path(MACDEC_SOURCE_DIR) / "results" / "dpomdp", dir = base / "dpomdp";
  fs::copy(committed, dir, fs::copy_options::recursive);
  for (const char* f : {"claims.md", "report.md", "summary.csv", "estimators.csv"}) fs::remove(dir / f);
  fs::copy(committed / "report.md", dir / "report.md");  // its wall-time line is kept
  const auto out = base / "out.txt", err = base / "err.txt";
  const std::string config = std::string(MACDEC_SOURCE_DIR) + "/configs/dpomdp.json";
  REQUIRE(macdec("dpomdp-sweep " + config + " --output-dir " + dir.string() + " --reports-only", out, err) == 0);
  for (const char* f : {"claims.md", "report.md", "summary.csv", "estimators.csv"}) {
    INFO(f);
    CHECK(read_text(dir / f) == read_text(committed / f));
  }
  // One record short: refused, naming the file.
  {
    std::ifstream in(committed / "records.jsonl");
    std::ostringstream keep;
    std::string line;
    std::getline(in, line);
    keep << line << "\n";
    std::ofstream(dir / "records.jsonl") << keep.str();
  }
  CHECK(macdec("dpomdp-sweep " + config + " --output-dir " + dir.string() + " --reports-only", out, err) != 0);
  CHECK_THAT(read_text(err), Catch::Contains("records.jsonl") && Catch::Contains("not finished"));
}
