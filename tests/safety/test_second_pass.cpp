// Issue 21, the second safety pass: no command runs through figure text, no input is ever
// overwritten, no output can hang, no input exhausts time or memory, nothing is accepted
// silently, and every message names its file or option. Command-line cases run the real
// program from an argument vector, each bounded by a timeout (a hang fails the test).
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "engine/io/atomic_file.hpp"
#include "engine/gnuplot_text.hpp"
#include "engine/json_input.hpp"
#include "engine/io/output_path.hpp"
#include "engine/io/text_file.hpp"
#include "experiments/sweep/figures.hpp"
#include "experiments/sweep/output_folder.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "learning/dataset.hpp"
#include "learning/memory_estimate.hpp"
#include "safety_helpers.hpp"

using namespace safety;

namespace {

constexpr double kTimeout = 120;  // seconds; every case here ends in well under that

// The one line a failing command prints (stderr without its newline), checked to be one line.
std::string one_error_line(const Run& r) {
  REQUIRE_FALSE(r.timed_out);
  CHECK(r.signal == 0);
  REQUIRE_FALSE(r.err.empty());
  CHECK(r.err.back() == '\n');
  const std::string line = r.err.substr(0, r.err.size() - 1);
  CHECK(line.find('\n') == std::string::npos);
  return line;
}

std::string json_error(std::string_view text, const std::string& file, std::size_t line = 0) {
  try {
    engine::parse_json_text(text, file, line);
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "accepted";
}

experiments::SweepOptions quiet_options() {
  experiments::SweepOptions o;
  o.threads = 2;
  o.figures = false;
  return o;
}

// What throws from a sweep of `config` (its message), or "ran".
std::string sweep_error(const nlohmann::json& config, const fs::path& file, const experiments::SweepOptions& o) {
  try {
    experiments::run_sweep(experiments::parse_sweep_config(config, file.string()), o);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "ran";
}

}  // namespace

// --- 1. gnuplot ----------------------------------------------------------------------------

TEST_CASE("gnuplot strings are single-quoted literals that keep every character but control ones", "[safety][gnuplot]") {
  CHECK(engine::gnuplot_string("plain") == "'plain'");
  CHECK(engine::gnuplot_string("it's") == "'it''s'");
  CHECK(engine::gnuplot_string("a`b`\"c\"\\d@e$(f)") == "'a`b`\"c\"\\d@e$(f)'");
  CHECK(engine::gnuplot_string("1\n2\r3\t4\x7f" "5") == "'1 2 3 4 5'");
  CHECK(engine::gnuplot_comment("stem\nplot x \\") == "stem plot x");
}

TEST_CASE("the script check finds every way gnuplot runs a command", "[safety][gnuplot]") {
  CHECK(engine::gnuplot_script_risk("set title 'a`id`b' noenhanced\nplot 'f.dat' index 0 title 'x'\n").empty());
  CHECK(engine::gnuplot_script_risk("set title \"a\"\n") ==
        "line 1: a double-quoted string (gnuplot substitutes backquotes in it)");
  CHECK(engine::gnuplot_script_risk("set title 'a'`id`\n") == "line 1: a backquote outside a single-quoted string");
  CHECK(engine::gnuplot_script_risk("set title 'a'\nx = system('id')\n") == "line 2: the command word 'system'");
  CHECK(engine::gnuplot_script_risk("  !touch X\n") == "line 1: a shell line ('!')");
  CHECK(engine::gnuplot_script_risk("set title @m\n") == "line 1: a macro ('@')");
  CHECK(engine::gnuplot_script_risk("plot '< touch X' using 1\n") ==
        "line 1: a file name that pipes from or to a command ('<')");
  CHECK(engine::gnuplot_script_risk("set output '|cat'\n") == "line 1: a file name that pipes from or to a command ('|')");
  CHECK(engine::gnuplot_script_risk("set title 'open\n") == "line 1: a control character inside a string");
  CHECK(engine::gnuplot_script_risk("# a comment \\\nplot 1\n") == "line 1: a comment continued onto the next line");
  CHECK(engine::gnuplot_script_risk("plot 1, \\\n  load 'x'\n") == "line 2: the command word 'load'");
}

TEST_CASE("figure text with backquotes, system(), newlines, backslashes and quotes runs nothing and is drawn literally",
          "[safety][gnuplot][sweep]") {
  const fs::path base = scratch("gnuplot_text");
  const fs::path out = base / "out `touch PWNED_DIR` $(touch PWNED_DIR2)";
  // Backquotes (which gnuplot runs inside double quotes too), a newline followed by a command,
  // an escaped quote that would close a double-quoted string, backslashes and single quotes.
  const std::string title = "x`touch PWNED`y\nsystem('touch PWNED2')\n!touch PWNED3\n\\\" . system(\"touch PWNED4\") # it's \\";
  nlohmann::json config = tiny_sweep(out);
  config["figures"] = nlohmann::json::array({{{"name", "k"}, {"x", "K"}, {"title", title}}});
  config["description"] = "`touch PWNED5`";
  const fs::path file = base / "cfg.json";
  write(file, config.dump(2));
  const Run r = macdec({"sweep", file.string(), "--threads", "2"}, base, kTimeout);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* name : {"PWNED", "PWNED2", "PWNED3", "PWNED4", "PWNED5", "PWNED_DIR", "PWNED_DIR2"})
    for (const fs::path& where : {base, out, fs::path(MACDEC_SOURCE_DIR)}) CHECK_FALSE(fs::exists(where / name));
  // The title is shown as it is written, control characters as spaces (gnuplot's SVG escapes
  // only <, > and &, none of which it holds).
  const std::string shown = "x`touch PWNED`y system('touch PWNED2') !touch PWNED3 \\\" . system(\"touch PWNED4\") # it's \\";
  for (const char* svg : {"fig_test_value_k.svg", "fig_onpolicy_value_k.svg"}) {
    const std::string text = slurp(out / svg);
    CHECK(text.find("<svg") != std::string::npos);
    CHECK(text.find(shown) != std::string::npos);
  }
  CHECK(fs::file_size(out / "fig_test_value_k.png") > 0);
  for (const char* gp : {"fig_test_value_k.gp", "fig_onpolicy_value_k.gp", "fig_estimator_audit.gp"})
    CHECK(engine::gnuplot_script_risk(slurp(out / gp)).empty());
}

TEST_CASE("a figure name or sweep name that could reach a script as a file name is refused", "[safety][gnuplot]") {
  const fs::path base = scratch("gnuplot_names");
  nlohmann::json config = tiny_sweep(base / "out");
  config["figures"] = nlohmann::json::array({{{"name", "k`id`"}, {"x", "K"}}});
  CHECK_THROWS_WITH(experiments::parse_sweep_config(config, "c.json"),
                    "c.json: figures[0].name: expected letters, digits, '-' or '_' only (it names files)");
  config = tiny_sweep(base / "out");
  config["name"] = "a'b";
  CHECK_THROWS_WITH(experiments::parse_sweep_config(config, "c.json"),
                    "c.json: name: expected letters, digits, '-' or '_' only (it names the output folder), got \"a'b\"");
}

// --- 2. inputs never overwritten -------------------------------------------------------------

TEST_CASE("learn --select rollouts --out equal to its --scenario is refused and the scenario is untouched",
          "[safety][inputs][cli]") {
  const fs::path dir = scratch("learn_scenario_out");
  const fs::path scenario = dir / "s.json";
  fs::copy_file(sar(), scenario);
  const std::string before = slurp(scenario);
  const Run r = macdec({"learn", "--train", small_dataset().string(), "--algo", "isem", "--M", "2", "--select",
                        "rollouts", "--rollouts", "2", "--scenario", scenario.string(), "--out", scenario.string()},
                       MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec learn: error: --out " + scenario.string() + " is also the input --scenario " +
                                 scenario.string() + "; refusing to overwrite an input");
  CHECK(slurp(scenario) == before);
}

TEST_CASE("a sweep never writes through a symlink in its folder", "[safety][inputs][sweep]") {
  const fs::path base = scratch("sweep_symlink");
  const fs::path out = base / "out", cfg = base / "cfg.json";
  write(cfg, "{\"precious\": true}\n");
  fs::create_directories(out);
  fs::create_symlink("../cfg.json", out / "report.md");
  CHECK(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) ==
        (out / "report.md").string() +
            ": is a symbolic link; the files of an output folder are the program's own, it never writes through a link "
            "(remove it)");
  CHECK(slurp(cfg) == "{\"precious\": true}\n");
  CHECK_FALSE(fs::exists(out / "config.json"));
}

TEST_CASE("a sweep never writes over an input that lies inside its folder", "[safety][inputs][sweep]") {
  const fs::path base = scratch("sweep_input_inside");
  const fs::path out = base / "out";
  fs::create_directories(out);
  const fs::path scenario = out / "summary.csv";
  fs::copy_file(sar(), scenario);
  const std::string before = slurp(scenario);
  CHECK(sweep_error(tiny_sweep(out, scenario.string()), base / "micro.json", quiet_options()) ==
        scenario.string() + " is the input scenario " + scenario.string() +
            "; refusing to overwrite an input (it lies in the output folder " + out.string() + ")");
  CHECK(slurp(scenario) == before);
}

TEST_CASE("a protected input is refused at write time too, also through a link made later", "[safety][inputs]") {
  const fs::path dir = scratch("protected_write");
  const fs::path input = dir / "input.json", link = dir / "link.json";
  write(input, "{}\n");
  engine::protect_input(input, "--scenario");
  fs::create_symlink("input.json", link);
  CHECK_THROWS_WITH(engine::write_file_atomically(link, "x"), link.string() + " (-> " + fs::canonical(link).string() +
                                                                  ") is the input --scenario " + input.string() +
                                                                  "; refusing to overwrite an input");
  CHECK(slurp(input) == "{}\n");
}

// --- 3. no hangs -------------------------------------------------------------------------------

TEST_CASE("collect --out FIFO is refused at once instead of blocking", "[safety][hang][cli]") {
  const fs::path dir = scratch("collect_fifo");
  const fs::path fifo = dir / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  const Run r = macdec({"collect", "-K", "2", "--threads", "1", "--out", fifo.string()}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec collect: error: --out " + fifo.string() +
                                 ": is a FIFO (named pipe); a result is a file, never written into a pipe (use - for "
                                 "standard output)");
  CHECK(fs::is_fifo(fifo));
}

TEST_CASE("a FIFO inside a sweep folder is refused before any work", "[safety][hang][sweep]") {
  const fs::path base = scratch("sweep_fifo");
  const fs::path out = base / "out";
  fs::create_directories(out);
  REQUIRE(::mkfifo((out / "summary.csv").c_str(), 0644) == 0);
  const fs::path cfg = base / "cfg.json";
  write(cfg, tiny_sweep(out).dump());
  const Run r = macdec({"sweep", cfg.string(), "--threads", "1"}, base, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec sweep: error: " + (out / "summary.csv").string() +
                                 ": is a FIFO (named pipe); refusing to replace it with a result file");
  CHECK_FALSE(fs::exists(out / "records.jsonl"));
}

TEST_CASE("standard output and /dev/null still work as outputs", "[safety][hang][cli]") {
  for (const char* where : {"/dev/null", "-", "/dev/stdout"}) {
    const Run r = macdec({"collect", "-K", "1", "--threads", "1", "--out", where}, MACDEC_SOURCE_DIR, kTimeout);
    INFO(where << ": " << r.err);
    CHECK(r.code == 0);
    // The dataset (its header first), then the summary line.
    if (std::string(where) != "/dev/null") {
      CHECK(r.out.rfind("{\"agents\":", 0) == 0);
      CHECK(r.out.find("\n{\"decisions\":") != std::string::npos);
      CHECK(r.out.find("wrote " + std::string(where) + ": 1 episodes, ") != std::string::npos);
    }
  }
}

// --- 4. time and memory ------------------------------------------------------------------------

TEST_CASE("nesting deeper than 64 levels is refused where it starts, with a short message", "[safety][bounds]") {
  CHECK(json_error(std::string(64, '[') + std::string(64, ']'), "f.json") == "accepted");
  CHECK(json_error(std::string(65, '[') + std::string(65, ']'), "f.json") ==
        "f.json:1: " + [] {
          std::string p;
          for (int i = 0; i < 64; ++i) p += "[0]";
          return p;
        }() + ": not valid JSON (column 65): expected at most 64 nested arrays and objects");
  const std::string message = json_error(std::string(2'000'000, '['), "deep.jsonl", 1);
  CHECK(message.rfind("deep.jsonl:1: [0][0]", 0) == 0);
  CHECK(message.find("expected at most 64 nested arrays and objects") != std::string::npos);
  CHECK(message.size() < 1000);
}

TEST_CASE("a dataset of two million '[' is refused by learn at once", "[safety][bounds][cli]") {
  const fs::path dir = scratch("deep_dataset");
  write(dir / "deep.jsonl", std::string(2'000'000, '[') + "\n");
  const Run r = macdec({"learn", "--train", (dir / "deep.jsonl").string(), "--out", (dir / "c.json").string()},
                       MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  const std::string line = one_error_line(r);
  CHECK(line.rfind("macdec learn: error: " + (dir / "deep.jsonl").string() + ":1: [0][0][0]", 0) == 0);
  CHECK(line.find(": not valid JSON (column 65): expected at most 64 nested arrays and objects") != std::string::npos);
  CHECK(line.size() < 1000);
}

TEST_CASE("a message holding a huge key or a newline stays one short line", "[safety][bounds]") {
  const std::string key(1'000'000, 'k');
  const std::string message = json_error("{\"" + key + "\": [1, }", "f.json");
  CHECK(message.size() < 1000);
  CHECK(message.rfind("f.json:1: kkkk", 0) == 0);
  CHECK(message.find("...") != std::string::npos);
  CHECK(engine::InputError("a\nb.json", "x\ty", "bad\x01").what() == std::string("a\\nb.json: x\\ty: bad\\x01"));
}

TEST_CASE("a dataset record longer than 16 MiB is refused before it is parsed", "[safety][bounds]") {
  const fs::path dir = scratch("long_record");
  const fs::path file = dir / "d.jsonl";
  {
    const std::string header = slurp(small_dataset()).substr(0, slurp(small_dataset()).find('\n') + 1);
    std::ofstream out(file, std::ios::binary);
    out << header << "{\"episode\": 0, \"junk\": [";
    const std::string chunk(1 << 20, '1');
    for (int i = 0; i < 17; ++i) out << chunk;
    out << "]}\n";
  }
  CHECK_THROWS_WITH(learning::load_dataset(file),
                    file.string() + ":2: a record longer than 16 MiB (the limit of a dataset line); refusing to parse it");
}

#if !defined(__SANITIZE_ADDRESS__)
TEST_CASE("allocation failure is the one-line error, never an abort", "[safety][bounds][cli]") {
  // A record just under the line limit whose parse needs far more memory than a 160 MB address
  // space (set by prlimit) gives: std::bad_alloc reaches main's catch.
  const fs::path dir = scratch("bad_alloc");
  const fs::path file = dir / "d.jsonl";
  {
    const std::string header = slurp(small_dataset()).substr(0, slurp(small_dataset()).find('\n') + 1);
    std::ofstream out(file, std::ios::binary);
    out << header << "{\"episode\": 0, \"junk\": [";
    std::string chunk;
    for (int i = 0; i < (1 << 19); ++i) chunk += "1,";
    for (int i = 0; i < 15; ++i) out << chunk;
    out << "1]}\n";
  }
  engine::ChildProcess p;
  p.argv = {"prlimit", "--as=167772160", MACDEC_BINARY, "learn", "--train", file.string(), "--out",
            (dir / "c.json").string()};
  p.stdout_file = dir / "out.txt";
  p.stderr_file = dir / "err.txt";
  p.timeout_seconds = kTimeout;
  const engine::ChildResult r = engine::run_child(p);
  REQUIRE(r.started);
  CHECK_FALSE(r.timed_out);
  CHECK(r.signal == 0);
  CHECK(r.exit_code == 1);
  CHECK(slurp(dir / "err.txt") ==
        "macdec learn: error: out of memory: the inputs or sizes asked for more memory than this machine could give (see "
        "the limits in docs/safety.md)\n");
}
#endif

TEST_CASE("collect -K beyond the machine's memory is refused with an estimate before it starts", "[safety][bounds][cli]") {
  const fs::path dir = scratch("collect_memory");
  const Run r = macdec({"collect", "-K", "100000000", "--threads", "1", "--out", (dir / "d.jsonl").string()},
                       MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 2);
  const std::string line = one_error_line(r);
  CHECK(line.rfind("macdec collect: -K 100000000: collecting would need about ", 0) == 0);
  CHECK(line.find(" per episode, held in memory and written as text), more than the ") != std::string::npos);
  CHECK(line.find(" of this machine; collect fewer episodes per file (--first-episode) (see macdec collect --help)") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(dir / "d.jsonl"));
}

TEST_CASE("the memory message names --M when the slots, not the nodes, are too many", "[safety][bounds]") {
  // One agent with 1e6 observations and 10 actions: one slot of 1 node is ~0.1 GB.
  const std::vector<learning::AgentSpec> agents{{"a", 1'000'000, 10}};
  const double one = learning::learning_bytes(agents, 1, 1, 8), have = learning::physical_memory_bytes();
  REQUIRE(one < have);
  const int slots = static_cast<int>(have / one) + 2;
  try {
    learning::check_learning_memory(agents, 1, slots, 8, "--Q", "--M");
    FAIL("accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).rfind("--M " + std::to_string(slots) + " (with --Q 1): learning " + std::to_string(slots) +
                                          " slot(s) with 1 nodes per agent needs about ",
                                      0) == 0);
  }
}

// --- 5. accepted silently ----------------------------------------------------------------------

TEST_CASE("a duplicate key is refused naming the key and both places", "[safety][strict]") {
  CHECK(json_error("{\n  \"repetitions\": 1,\n  \"repetitions\": 2\n}", "c.json") ==
        "c.json:3: repetitions: duplicate key \"repetitions\" at lines 2 and 3: expected each key once in an object");
  CHECK(json_error("{\"victims\": {\"count\": 6, \"count\": 1}}", "s.json") ==
        "s.json:1: victims.count: duplicate key \"count\" at columns 14 and 26 of this line: expected each key once in an "
        "object");
  CHECK(json_error("{\"a\": 1, \"a\": 1}", "d.jsonl", 7) ==
        "d.jsonl:7: a: duplicate key \"a\" at columns 2 and 10: expected each key once in an object");
  CHECK(json_error("{\"a\": {\"b\": 1}, \"b\": 2}", "ok.json") == "accepted");
}

TEST_CASE("a scenario whose robots cannot carry any victim is refused naming carry_capacity", "[safety][strict][cli]") {
  const fs::path dir = scratch("no_carrier");
  nlohmann::json s = sar_json();
  s["robot_types"]["ugv"]["carry_capacity"] = 0;
  write(dir / "zero.json", s.dump(2));
  Run r = macdec({"simulate", "--scenario", (dir / "zero.json").string(), "--episodes", "1"}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec simulate: error: " + (dir / "zero.json").string() +
                                 ": robots: no robot can carry a victim (types \"ugv\" (carry_capacity 0), \"uav\" "
                                 "(carry_capacity 0)), so no victim can ever be saved; expected at least one robot of a "
                                 "type with carry_capacity >= 1");
  s = sar_json();
  nlohmann::json uav_only = nlohmann::json::array();
  for (const auto& robot : s["robots"])
    if (robot["type"] == "uav") uav_only.push_back(robot);
  REQUIRE(uav_only.size() >= 1);
  s["robots"] = uav_only;
  write(dir / "uav.json", s.dump(2));
  r = macdec({"collect", "--scenario", (dir / "uav.json").string(), "-K", "1", "--out", (dir / "d.jsonl").string()},
             MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec collect: error: " + (dir / "uav.json").string() +
                                 ": robots: no robot can carry a victim (types \"uav\" (carry_capacity 0)), so no victim "
                                 "can ever be saved; expected at least one robot of a type with carry_capacity >= 1");
  CHECK_FALSE(fs::exists(dir / "d.jsonl"));
}

TEST_CASE("robots that can never communicate give a warning naming the field", "[safety][strict][cli]") {
  const fs::path dir = scratch("no_comm");
  nlohmann::json s = sar_json();
  s["communication"]["ranges"] = nlohmann::json::array();
  write(dir / "silent.json", s.dump(2));
  Run r = macdec({"simulate", "--scenario", (dir / "silent.json").string(), "--episodes", "1"}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 0);
  CHECK(r.err.find("macdec simulate: warning: " + (dir / "silent.json").string() +
                   ": communication.ranges: no pair of robots has a range, so the robots never communicate (each acts "
                   "on its own observations only)\n") != std::string::npos);
  s = sar_json();
  s["communication"]["success_probability"] = 0;
  write(dir / "lossy.json", s.dump(2));
  r = macdec({"simulate", "--scenario", (dir / "lossy.json").string(), "--episodes", "1"}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 0);
  CHECK(r.err.find(": communication.success_probability: 0, so the robots never communicate") != std::string::npos);
}

TEST_CASE("a damaged references.json ([] or a missing row) is an error, not missing rows", "[safety][strict][sweep]") {
  const fs::path base = scratch("references_damaged");
  const fs::path out = base / "out";
  REQUIRE(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) == "ran");
  write(out / "references.json", "[]\n");
  CHECK(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) ==
        (out / "references.json").string() +
            ": expected the expert row and one behaviour row per grid.rho (0.85), got 0 rows, 0 of them for expert "
            "rho=1 (a damaged file: remove it to recompute it)");
}

TEST_CASE("records in a folder without experiment.json are never resumed", "[safety][strict][sweep]") {
  const fs::path base = scratch("resume_no_experiment");
  const fs::path out = base / "out";
  REQUIRE(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) == "ran");
  fs::remove(out / "experiment.json");
  const std::string records = slurp(out / "records.jsonl");
  CHECK(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) ==
        (base / "micro.json").string() + ": output_dir: the output folder " + out.string() +
            " holds records (records.jsonl) but no experiment.json, so the scenario they were computed on cannot be "
            "checked; use another output_dir or remove the folder");
  CHECK(slurp(out / "records.jsonl") == records);
}

TEST_CASE("learn --select rollouts refuses a scenario other than the dataset's", "[safety][strict][cli]") {
  const fs::path dir = scratch("rollouts_scenario");
  const std::string other = std::string(MACDEC_SOURCE_DIR) + "/configs/scenarios/sar-obstacles.json";
  const Run r = macdec({"learn", "--train", small_dataset().string(), "--algo", "isem", "--M", "2", "--select",
                        "rollouts", "--rollouts", "2", "--scenario", other, "--out", (dir / "c.json").string()},
                       MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  const std::string line = one_error_line(r);
  CHECK(line.rfind("macdec learn: error: --scenario " + other + ": its content hash ", 0) == 0);
  CHECK(line.find(" differs from the scenario_hash ") != std::string::npos);
  CHECK(line.find(" of the dataset " + small_dataset().string() +
                  "; on-policy runs must be of the scenario the data was collected on") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "c.json"));
}

TEST_CASE("one lock per sweep folder: a shard and a full sweep never run together", "[safety][strict][sweep]") {
  const fs::path base = scratch("folder_lock");
  const fs::path out = base / "out";
  fs::create_directories(out);
  const std::string busy = out.string() + ": another sweep is writing this folder right now (it holds " +
                           (out / "sweep.lock").string() + "); wait for it to finish, or use another output_dir";
  experiments::SweepOptions shard = quiet_options();
  shard.shard = experiments::Shard{0, 2};
  {
    // A full sweep holds the folder: a shard is refused.
    const experiments::FolderLock full(out / "sweep.lock");
    CHECK(sweep_error(tiny_sweep(out), base / "micro.json", shard) == busy);
  }
  {
    // A shard holds it (shared): the full sweep is refused, another shard is not.
    const experiments::FolderLock other_shard(out / "sweep.lock", true);
    CHECK(sweep_error(tiny_sweep(out), base / "micro.json", quiet_options()) == busy);
    CHECK(sweep_error(tiny_sweep(out), base / "micro.json", shard) == "ran");
  }
}

// --- 6. messages that name their option or file ------------------------------------------------

TEST_CASE("a path with invalid UTF-8 is refused naming its option, and sweep leaves no folder", "[safety][names][cli]") {
  const fs::path dir = scratch("bad_utf8");
  const std::string bad = (dir / "a\xff.json").string();
  const std::size_t at = dir.string().size() + 2;
  Run r = macdec({"simulate", "--scenario", bad, "--episodes", "1"}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 2);
  CHECK(one_error_line(r) == "macdec simulate: --scenario: expected valid UTF-8 (paths and names are recorded in JSON "
                             "outputs), got an invalid UTF-8 byte 0xFF at index " +
                                 std::to_string(at) + " (see macdec simulate --help)");
  r = macdec({"learn", "--train", small_dataset().string(), "--out", bad}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 2);
  CHECK(one_error_line(r).rfind("macdec learn: --out: expected valid UTF-8", 0) == 0);
  const fs::path cfg = dir / "cfg.json";
  write(cfg, tiny_sweep(dir / "unused").dump());
  r = macdec({"sweep", cfg.string(), "--output-dir", bad}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 2);
  CHECK(one_error_line(r).rfind("macdec sweep: --output-dir: expected valid UTF-8", 0) == 0);
  CHECK_FALSE(fs::exists(bad));
  CHECK(engine::utf8_problem("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80").empty());
  CHECK(engine::utf8_problem("\xc3") == "an invalid UTF-8 byte 0xC3 at index 0");
  CHECK(engine::utf8_problem("ab\xed\xa0\x80") == "an invalid UTF-8 byte 0xED at index 2");  // a surrogate
  CHECK(engine::utf8_problem("\xc0\xaf") == "an invalid UTF-8 byte 0xC0 at index 0");        // overlong
}

TEST_CASE("a 251-character file name is written; a name over 255 bytes is refused naming the limit", "[safety][names][cli]") {
  const fs::path dir = scratch("long_name");
  const std::string name(251, 'n');
  Run r = macdec({"collect", "-K", "1", "--threads", "1", "--out", (dir / name).string()}, MACDEC_SOURCE_DIR, kTimeout);
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(fs::file_size(dir / name) > 0);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  CHECK(entries == 1);  // no temporary left
  const std::string too_long(256, 'n');
  r = macdec({"collect", "-K", "1", "--threads", "1", "--out", (dir / too_long).string()}, MACDEC_SOURCE_DIR, kTimeout);
  CHECK(r.code == 1);
  CHECK(one_error_line(r) == "macdec collect: error: --out " + (dir / too_long).string() +
                                 ": the file name has 256 bytes, more than the 255 a file name may have");
}
