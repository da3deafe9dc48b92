// A sweep over 3 MPI ranks (oversubscribed on 2 cores) gives the single-process records and
// summary, and both worker ranks run cells (the dispatcher's log says how many each ran).
// Runs the real program under mpirun, as a user would.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "engine/io/child_process.hpp"
#include "engine/json_input.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "experiments/sweep/sweep_runner.hpp"
#include "sweep_fixtures.hpp"
#include "tests/test_temp_dir.hpp"

using namespace experiments;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using sweep_fixtures::records_without_timings;

}  // namespace

TEST_CASE("mpirun -np 3 gives the records and summary of the single-process sweep", "[sweep][mpi]") {
  const auto base = test_support::fresh_temp_dir("mpi");
  const auto single = base / "single", ranks = base / "ranks";
  {
    SweepOptions options;
    options.threads = 1;
    options.figures = false;
    run_sweep(parse_sweep_config(sweep_fixtures::tiny_config(single, "tiny_mpi"), "tiny.json"), options);
  }
  const fs::path config = base / "tiny.json";
  std::ofstream(config) << sweep_fixtures::tiny_config(ranks, "tiny_mpi").dump(2);
  // No shell: mpirun from an argument vector.
  engine::ChildProcess mpirun;
  mpirun.argv = {"mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "3", MACDEC_BINARY, "sweep", config.string(),
                 "--threads", "1", "--no-figures"};
  mpirun.stdout_file = base / "mpi.log";
  mpirun.stderr_file = base / "mpi.err.log";
  INFO("see " << (base / "mpi.log").string());
  REQUIRE(engine::run_child(mpirun).ok());
  // Rank 0 only dispatches: each of the 2 worker ranks must have run cells, or a rank 0 that
  // ran everything itself would pass the comparisons below.
  std::string log;
  for (const char* name : {"mpi.log", "mpi.err.log"}) {
    std::ifstream log_file(base / name);
    log += std::string((std::istreambuf_iterator<char>(log_file)), std::istreambuf_iterator<char>());
  }
  INFO(log);
  const std::string label = "cells run per MPI rank:";
  const auto at = log.find(label);
  REQUIRE(at != std::string::npos);
  std::istringstream line(log.substr(at + label.size(), log.find('\n', at) - at - label.size()));
  std::string by_1_text, by_2_text, rest;
  line >> by_1_text >> by_2_text;
  REQUIRE_FALSE(static_cast<bool>(line >> rest));  // two workers, no more
  REQUIRE(by_1_text.rfind("1=", 0) == 0);
  REQUIRE(by_2_text.rfind("2=", 0) == 0);
  const int by_1 = std::stoi(by_1_text.substr(2)), by_2 = std::stoi(by_2_text.substr(2));
  CHECK(by_1 >= 1);
  CHECK(by_2 >= 1);
  CHECK(static_cast<std::size_t>(by_1 + by_2) == records_without_timings(ranks).size());
  CHECK(records_without_timings(ranks) == records_without_timings(single));
  CHECK(engine::read_json_file((ranks / "claims.json").string()) == engine::read_json_file((single / "claims.json").string()));
  CHECK(engine::read_json_file((ranks / "references.json").string()) == engine::read_json_file((single / "references.json").string()));
}
