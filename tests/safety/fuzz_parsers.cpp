// A deterministic mutation driver for every parser of the program (dataset, controller,
// scenario, sweep config, trace, records): seeded byte flips, truncations, splices and
// insertions of hostile tokens into valid files. Each parser runs for a bounded time and a
// bounded number of inputs; it must never crash or hang, and may only throw the project's
// error types (std::runtime_error and std::invalid_argument families, never a JSON library
// exception, std::out_of_range, std::length_error or std::bad_alloc).
#include <chrono>
#include <functional>
#include <random>
#include <sstream>
#include <typeinfo>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "engine/io/text_file.hpp"
#include "experiments/render/trace_reader.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/trace.hpp"
#include "safety_helpers.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

const char* const kTokens[] = {"1e400", "-1e400", "NaN", "null", "-1", "0", "1e-320", "18446744073709551616",
                               "99999999999", "\"\"", "[]", "{}", "[[[[", "}}}", "\"x\":", ",", "\n", "\xff\xfe",
                               "1.0000001", "2147483648", "-2147483649", "true"};

std::string mutate(const std::vector<std::string>& seeds, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
  std::string s = seeds[pick(seeds.size())];
  const int edits = 1 + static_cast<int>(pick(4));
  for (int k = 0; k < edits && !s.empty(); ++k) {
    switch (pick(6)) {
      case 0:  // flip a byte
        s[pick(s.size())] ^= static_cast<char>(1 << pick(8));
        break;
      case 1:  // truncate
        s.resize(pick(s.size()));
        break;
      case 2: {  // splice in a piece of another seed
        const std::string& o = seeds[pick(seeds.size())];
        const std::size_t a = pick(o.size()), n = pick(std::min<std::size_t>(o.size() - a, 200));
        s.insert(pick(s.size()), o.substr(a, n));
        break;
      }
      case 3: {  // replace a number by a hostile token
        std::size_t at = pick(s.size());
        while (at < s.size() && !(std::isdigit(static_cast<unsigned char>(s[at])))) ++at;
        std::size_t end = at;
        while (end < s.size() && (std::isdigit(static_cast<unsigned char>(s[end])) || s[end] == '.' || s[end] == 'e' || s[end] == '-'))
          ++end;
        s.replace(std::min(at, s.size()), end - std::min(at, s.size()), kTokens[pick(std::size(kTokens))]);
        break;
      }
      case 4: {  // delete a range
        const std::size_t a = pick(s.size());
        s.erase(a, pick(std::min<std::size_t>(s.size() - a, 64)));
        break;
      }
      default:  // insert a hostile token
        s.insert(pick(s.size()), kTokens[pick(std::size(kTokens))]);
    }
  }
  return s;
}

struct Tally {
  std::size_t inputs = 0, accepted = 0, refused = 0;
};

// Runs `parse` on mutated inputs for at most `seconds` and `max_inputs`.
Tally fuzz(const std::string& name, const std::vector<std::string>& seeds, const std::function<void(const std::string&)>& parse,
           double seconds, std::size_t max_inputs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Tally t;
  const auto start = Clock::now();
  while (t.inputs < max_inputs && std::chrono::duration<double>(Clock::now() - start).count() < seconds) {
    const std::string input = mutate(seeds, rng);
    ++t.inputs;
    const auto t0 = Clock::now();
    std::string bad;
    try {
      parse(input);
      ++t.accepted;
    } catch (const nlohmann::json::exception& e) {
      bad = std::string("a JSON library exception: ") + e.what();
    } catch (const std::out_of_range& e) {
      bad = std::string("std::out_of_range: ") + e.what();
    } catch (const std::length_error& e) {
      bad = std::string("std::length_error: ") + e.what();
    } catch (const std::invalid_argument&) {
      ++t.refused;
    } catch (const std::runtime_error&) {
      ++t.refused;
    } catch (const std::exception& e) {
      bad = std::string(typeid(e).name()) + ": " + e.what();
    }
    const double took = std::chrono::duration<double>(Clock::now() - t0).count();
    if (took > 2.0) bad = "took " + std::to_string(took) + " s (a hang)";
    if (!bad.empty()) {
      const fs::path keep = fs::temp_directory_path() / ("macdec_fuzz_" + name + "_failure.txt");
      safety::write(keep, input);
      FAIL(name << ": input " << t.inputs << " (saved in " << keep.string() << ") gave " << bad);
    }
  }
  INFO(name << ": " << t.inputs << " inputs, " << t.accepted << " accepted, " << t.refused << " refused");
  CHECK(t.inputs > 0);
  return t;
}

constexpr double kSeconds = 3.0;  // per parser; the whole driver stays under 20 s
constexpr std::size_t kMaxInputs = 20000;

fs::path scratch_file(const std::string& name) { return safety::scratch("fuzz_" + name) / name; }

}  // namespace

TEST_CASE("fuzz: dataset parser", "[fuzz]") {
  const std::string valid = safety::slurp(safety::small_dataset());
  std::vector<std::string> seeds{valid};
  std::istringstream in(valid);
  std::string header, ep;
  std::getline(in, header);
  std::getline(in, ep);
  seeds.push_back(header + "\n" + ep + "\n");
  const fs::path file = scratch_file("d.jsonl");
  fuzz("dataset", seeds, [&](const std::string& text) {
    safety::write(file, text);
    learning::load_dataset(file);
  }, kSeconds, kMaxInputs, 1);
}

TEST_CASE("fuzz: controller parser", "[fuzz]") {
  const fs::path dir = safety::scratch("fuzz_controller_seed");
  REQUIRE(safety::macdec({"learn", "--algo", "poem", "--Q", "2", "--max-iter", "2", "--train", safety::small_dataset().string(),
                          "--out", (dir / "c.json").string()}).code == 0);
  const std::vector<std::string> seeds{safety::slurp(dir / "c.json"), json::parse(safety::slurp(dir / "c.json")).dump(1)};
  fuzz("controller", seeds, [](const std::string& text) { learning::controller_from_json(text, "fuzz.json"); }, kSeconds,
       kMaxInputs, 2);
}

TEST_CASE("fuzz: scenario parser", "[fuzz]") {
  const std::vector<std::string> seeds{safety::slurp(safety::sar()),
                                       safety::slurp(std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar-obstacles.json")};
  fuzz("scenario", seeds, [](const std::string& text) { models::parse_scenario(text, "fuzz.json"); }, kSeconds, kMaxInputs, 3);
}

TEST_CASE("fuzz: sweep config parser", "[fuzz]") {
  std::vector<std::string> seeds;
  for (const char* f : {"quick.json", "fig2b.json", "fig2c.json", "fig2d.json"})
    seeds.push_back(safety::slurp(std::string(MACDEC_SOURCE_DIR) + "/configs/" + f));
  const fs::path file = scratch_file("config.json");
  fuzz("sweep_config", seeds, [&](const std::string& text) {
    safety::write(file, text);
    experiments::load_sweep_config(file.string());
  }, kSeconds, kMaxInputs, 4);
}

TEST_CASE("fuzz: trace parser", "[fuzz]") {
  const fs::path dir = safety::scratch("fuzz_trace_seed");
  REQUIRE(safety::macdec({"simulate", "-n", "1", "--policy", "expert", "--trace", (dir / "t.json").string()}).code == 0);
  const std::vector<std::string> seeds{safety::slurp(dir / "t.json")};
  const fs::path file = scratch_file("t.json");
  fuzz("trace", seeds, [&](const std::string& text) {
    safety::write(file, text);
    experiments::render::read_trace_file(file.string());
  }, kSeconds, 3000, 5);
}

TEST_CASE("fuzz: records parser", "[fuzz]") {
  const std::string record =
      R"({"K":6,"M":1,"Q":1,"algorithm":"poem","best_eval_per_iteration":[0.5],"collect_seconds":0.1,"eval_value":0.5,"evaluate_seconds":0.2,"isem_iterations":1,"isem_restarts":0,"learn_seconds":0.3,"onpolicy_se":0.1,"onpolicy_value":0.4,"poem_iterations":5,"poem_runs":1,"repetition":0,"rho":0.85,"test_ess":1.5,"test_value":0.2,"victims_lost":1.0,"victims_saved":3.0})";
  const std::vector<std::string> seeds{record + "\n", record + "\n" + record + "\n", record + "\n" + record};
  const fs::path file = scratch_file("records.jsonl");
  const auto config = experiments::parse_sweep_config(safety::tiny_sweep(file.parent_path()), "micro.json");
  const auto cells = experiments::enumerate_cells(config);
  fuzz("records", seeds, [&](const std::string& text) {
    safety::write(file, text);
    experiments::check_records_file(file.string(), cells);
    experiments::RecordStore store(file.string());
    store.load();
  }, kSeconds, kMaxInputs, 6);
}
