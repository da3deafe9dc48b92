#pragma once
// The output folder of a sweep: which experiment it holds, who writes it, and what a resume
// may trust.
//  - experiment.json records the experiment: the config without output_dir and scenario
//    path, the scenario's content hash and the program version. A resume whose experiment
//    differs in any of them is refused; a folder that was moved, or an --output-dir spelled
//    differently (trailing slash, relative path), is the same experiment.
//  - One flock per folder (sweep.lock: exclusive for a full sweep or a merge, shared by the
//    shards) and one per record file: a second sweep into the same folder, or a shard beside a
//    full sweep, refuses at once with a clear message instead of doing all the work again.
//  - Stale temporaries (`*.tmp.<pid>.*` of a process that no longer runs) are removed.
//  - The records are checked line by line against the grid.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/sweep/records.hpp"
#include "experiments/sweep/references.hpp"
#include "experiments/sweep/sweep_config.hpp"
#include "models/scenario.hpp"

namespace experiments {

// Holds an exclusive flock on `lock_file` (created if missing) until destroyed. Throws
// std::runtime_error when another process holds it.
class FolderLock {
 public:
  // shared: a flock that other shared holders may hold too (the shards of one folder), but no
  // exclusive one (a full sweep, a merge).
  explicit FolderLock(const std::filesystem::path& lock_file, bool shared = false);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// The experiment a folder holds: config.source without output_dir and scenario, plus the
// scenario hash and the program version.
nlohmann::json experiment_identity(const SweepConfig& config, const std::string& scenario_hash);

// The records of another sweep's folder that this sweep may take as its own: that folder's
// experiment must equal this one apart from what does not change a cell's record (name,
// description, grid, algorithms, figures). Throws engine::InputError naming the folder and the first
// difference, or a folder that holds no experiment.json. Reads only; never writes there.
std::map<CellKey, CellRecord> reusable_records(const SweepConfig& config, const std::string& scenario_hash,
                                               const std::filesystem::path& other);
// The reference-policy rows of such a folder (the same checks; none when it has no
// references.json yet). The same experiment has the same reference seed and episode count.
std::vector<ReferenceRow> reusable_references(const SweepConfig& config, const std::string& scenario_hash,
                                              const std::filesystem::path& other);

// Refuses a folder that holds another experiment (engine::InputError naming the difference);
// otherwise writes config.json, experiment.json and version.json.
void claim_output_folder(const SweepConfig& config, const std::string& scenario_hash);

// Removes `*.tmp.<pid>.*` files of `dir` and its cache/ whose process is not running here.
// Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

// Checks every complete line of a record file: a valid record (integers where integers are
// expected) of a cell of `cells`. Throws engine::InputError "<file>:<line>: <field>: ...".
void check_records_file(const std::string& file, const std::vector<CellKey>& cells);

// Refuses a grid whose largest Q (with the largest M) cannot be learned in this machine's
// memory on the scenario's observation and macro-action counts (engine::InputError naming grid.Q).
void check_sweep_memory(const SweepConfig& config, const models::Scenario& scenario);

// Refuses (engine::OutputError) a folder holding a symbolic link, FIFO, socket or device among
// its files or those of cache/, or a file the sweep reads (engine::protect_input): the sweep replaces
// its files in place and never writes through a link or over an input.
void check_folder_files(const std::filesystem::path& dir);

}  // namespace experiments
