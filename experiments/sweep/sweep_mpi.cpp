#include "experiments/sweep/sweep_mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/mpi.hpp>
#include <boost/serialization/string.hpp>

#include "engine/json_input.hpp"
#include "experiments/progress.hpp"
#include "experiments/sweep/output_folder.hpp"

namespace experiments {

namespace mpi = boost::mpi;

namespace {

// Worker -> rank 0: "ready", with the record of the cell just finished (empty at first).
constexpr int kTagReady = 1;
// Rank 0 -> worker: the index of a cell to run, or -1 to stop.
constexpr int kTagWork = 2;
// Rank 0 -> all, after validation: "" to go on, or the error that stopped the sweep.
constexpr int kTagStart = 3;

// Waits for a message from `source` with `tag` without spinning a core: Open MPI's blocking
// receive busy-polls, which on a machine with as many cores as ranks takes a core from the
// workers. Probes with a sleep that backs off from 50 us to 5 ms (a cell takes seconds, so the
// added latency is negligible).
mpi::status wait_for_message(const mpi::communicator& world, int source, int tag) {
  auto pause = std::chrono::microseconds(50);
  for (;;) {
    if (const auto status = world.iprobe(source, tag)) return *status;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(5000));
  }
}

}  // namespace

bool launched_under_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(var); v && std::atoi(v) > 1) return true;
  return false;
}

namespace {
// An error before any cell ran that rank 0 sent to every rank: each stops by itself.
class StartupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

SweepOutcome run_ranks(const SweepConfig& config, const SweepOptions& options, mpi::communicator& world);
}  // namespace

SweepOutcome run_sweep_mpi(const SweepConfig& config, const SweepOptions& options, int& rank) {
  static std::optional<mpi::environment> environment;
  if (!environment) environment.emplace();
  mpi::communicator world;
  rank = world.rank();
  if (world.size() == 1) return run_sweep(config, options);
  try {
    return run_ranks(config, options, world);
  } catch (const StartupError&) {
    throw;  // every rank saw the same validation error and stops by itself
  } catch (const std::exception& e) {
    // Any other failure on one rank would leave the others waiting: stop the whole job. The
    // records written so far stay, and the next run resumes from them.
    std::cerr << "macdec sweep (MPI rank " << rank << "): error: " << e.what() << "\n";
    world.abort(1);
  }
  return {};
}

namespace {

// A worker rank: waits until rank 0 has validated the config and claimed the folder, then runs
// the cells it is sent until told to stop.
SweepOutcome run_worker(const SweepConfig& config, const SweepOptions& options, const std::vector<CellKey>& cells,
                        mpi::communicator& world, SweepOutcome outcome) {
  std::string error;
  wait_for_message(world, 0, kTagStart);
  world.recv(0, kTagStart, error);
  if (!error.empty()) throw StartupError(error);
  SweepContext context(config, options.threads, options.shared_runs, options.shared_run_bytes);
  world.send(0, kTagReady, std::string());
  for (;;) {
    long long index = -1;
    wait_for_message(world, 0, kTagWork);
    world.recv(0, kTagWork, index);
    if (index < 0) break;
    const CellRecord record = context.run(cells[static_cast<std::size_t>(index)]);
    world.send(0, kTagReady, to_json(record).dump());
    ++outcome.run;
  }
  return outcome;
}

// Rank 0's dispatcher loop: hands the pending cells to whichever worker is ready, stores the
// records they send back, and stops every worker when none are left.
void dispatch_cells(const SweepConfig& config, const SweepOptions& options, mpi::communicator& world,
                    std::size_t total, const std::vector<long long>& pending, RecordStore& store,
                    SweepOutcome& outcome) {
  std::ostringstream sink;
  std::ostream& log = options.log ? *options.log : sink;
  Progress progress(config.name + " cells (" + std::to_string(world.size() - 1) + " MPI workers)", total, log,
                    options.log ? options.terminal : 0);
  progress.update(outcome.already_done);
  std::size_t next = 0;
  int active = world.size() - 1;
  std::vector<std::size_t> cells_by_rank(static_cast<std::size_t>(world.size()), 0);
  while (active > 0) {
    std::string payload;
    const mpi::status probed = wait_for_message(world, mpi::any_source, kTagReady);
    const mpi::status status = world.recv(probed.source(), kTagReady, payload);
    if (!payload.empty()) {
      const engine::JsonSource source{"the record of MPI rank " + std::to_string(status.source())};
      store.append(record_from_json(engine::parse_json_text(payload, source.file), source));
      ++outcome.run;
      ++cells_by_rank[static_cast<std::size_t>(status.source())];
      progress.add();
    }
    const bool stop = options.stop_after && outcome.run >= options.stop_after;
    long long work = -1;
    if (!stop && next < pending.size()) work = pending[next++];
    world.send(status.source(), kTagWork, work);
    if (work < 0) --active;
  }
  progress.finish();
  // Which worker ran how many cells (the MPI test checks that every worker had work).
  log << "cells run per MPI rank:";
  for (int r = 1; r < world.size(); ++r) log << " " << r << "=" << cells_by_rank[static_cast<std::size_t>(r)];
  log << "\n";
}

SweepOutcome run_ranks(const SweepConfig& config, const SweepOptions& options, mpi::communicator& world) {
  const int rank = world.rank();
  if (options.shard) throw std::invalid_argument("--shard does not combine with MPI: every rank would run the same shard");

  const auto started = std::chrono::steady_clock::now();
  const auto cells = enumerate_cells(config);
  SweepOutcome outcome;
  outcome.total = cells.size();

  if (rank != 0) return run_worker(config, options, cells, world, outcome);

  std::optional<SweepContext> context;
  std::optional<FolderLock> folder_lock, lock;
  std::string error;
  try {
    context.emplace(config, options.threads, options.shared_runs, options.shared_run_bytes);
    folder_lock.emplace(std::filesystem::path(config.output_dir) / "sweep.lock");  // one sweep writes the folder
    lock.emplace(records_file(config, std::nullopt) + ".lock");
    remove_stale_temporaries(config.output_dir);
    check_records_file(records_file(config, std::nullopt), cells);
  } catch (const std::exception& e) {
    error = e.what();
  }
  // (Point-to-point rather than a broadcast, so that the workers can wait without spinning.)
  for (int r = 1; r < world.size(); ++r) world.send(r, kTagStart, error);
  if (!error.empty()) throw StartupError(error);

  RecordStore store(records_file(config, std::nullopt));
  store.load();
  std::vector<long long> pending;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (!store.contains(cells[i])) pending.push_back(static_cast<long long>(i));
  outcome.already_done = cells.size() - pending.size();

  dispatch_cells(config, options, world, cells.size(), pending, store, outcome);
  outcome.complete = store.records().size() >= cells.size();
  if (outcome.complete)
    context->finish(store, options.figures,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), outcome.run);
  return outcome;
}

}  // namespace

}  // namespace experiments
