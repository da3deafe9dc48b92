// Class 2: no shell anywhere. Figures run gnuplot from an argument vector in their folder.
#include <catch2/catch.hpp>

#include "engine/io/child_process.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "safety_helpers.hpp"

using namespace safety;

TEST_CASE("run_child passes arguments verbatim, without a shell", "[safety][shell]") {
  const fs::path dir = scratch("child_args");
  engine::ChildProcess p;
  p.argv = {"echo", "$(touch PWNED)", "`touch PWNED2`", "a;touch PWNED3", "it's \"quoted\""};
  p.working_directory = dir;
  p.stdout_file = dir / "out.txt";
  const auto r = engine::run_child(p);
  REQUIRE(r.ok());
  CHECK(slurp(dir / "out.txt") == "$(touch PWNED) `touch PWNED2` a;touch PWNED3 it's \"quoted\"\n");
  CHECK_FALSE(fs::exists(dir / "PWNED"));
  CHECK_FALSE(fs::exists(dir / "PWNED2"));
  CHECK_FALSE(fs::exists(dir / "PWNED3"));
}

TEST_CASE("run_child runs in a working directory whose name holds shell syntax", "[safety][shell]") {
  const fs::path dir = scratch("child_cwd") / "a $(touch X) `b` 'c' \"d\"\ne";
  fs::create_directories(dir);
  engine::ChildProcess p;
  p.argv = {"pwd"};
  p.working_directory = dir;
  p.stdout_file = dir / "pwd.txt";
  REQUIRE(engine::run_child(p).ok());
  CHECK(slurp(dir / "pwd.txt") == dir.string() + "\n");
  CHECK_FALSE(fs::exists(dir.parent_path() / "X"));
}

TEST_CASE("run_child reports a program that cannot start, and a failing exit code", "[safety][shell]") {
  engine::ChildProcess missing;
  missing.argv = {"macdec-no-such-program"};
  const auto r = engine::run_child(missing);
  CHECK_FALSE(r.started);
  CHECK_THAT(r.error, Catch::Contains("cannot run the program"));
  engine::ChildProcess fails;
  fails.argv = {"false"};
  const auto f = engine::run_child(fails);
  CHECK(f.started);
  CHECK(f.exit_code == 1);
  CHECK_FALSE(f.ok());
  CHECK_THROWS_AS(engine::run_child(engine::ChildProcess{}), std::invalid_argument);
}

TEST_CASE("a sweep into a folder named with $(...), backticks, quotes, spaces and a newline makes its figures and runs nothing else",
          "[safety][shell][sweep]") {
  const fs::path base = scratch("hostile_name");
  const fs::path out = base / "r $(touch PWNED) `touch PWNED2` 'q' \"dq\"\nnl";
  const auto config = experiments::parse_sweep_config(tiny_sweep(out), (base / "micro.json").string());
  experiments::SweepOptions options;
  options.threads = 2;
  options.figures = true;
  const auto outcome = experiments::run_sweep(config, options);
  REQUIRE(outcome.complete);
  CHECK(fs::file_size(out / "fig_test_value_k.png") > 0);
  CHECK(fs::file_size(out / "fig_onpolicy_value_k.svg") > 0);
  for (const fs::path& where : {base, out, fs::current_path(), fs::path(MACDEC_SOURCE_DIR)}) {
    CHECK_FALSE(fs::exists(where / "PWNED"));
    CHECK_FALSE(fs::exists(where / "PWNED2"));
  }
}
