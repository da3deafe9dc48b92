#pragma once
// The report writers of a complete sweep: from its records and reference rows, the summary
// tables, the estimator audit, the claims, the figures, report.md and timings.json (README,
// "Outputs"). Everything they write is a function of the records (timings aside).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/sweep/records.hpp"
#include "experiments/sweep/references.hpp"
#include "experiments/sweep/sweep_config.hpp"

namespace experiments {

// Where the time went: per-cell timings summed over the records (cells run concurrently, so
// the sums exceed the wall time), and the wall time of the run that completed the sweep.
nlohmann::json timings_json(const RecordStore& store, double wall_seconds, std::size_t cells_run, unsigned threads);
// timings.json of a complete sweep, checked before the report reads it (engine::InputError).
nlohmann::json read_timings_file(const std::filesystem::path& path);

// Writes timings.json, the records (sorted), summary, audit, claims, figures (with gnuplot when
// `figures`) and report.md into config.output_dir.
void write_outputs(const SweepConfig& config, const RecordStore& store, const std::vector<ReferenceRow>& refs,
                   bool figures, const nlohmann::json& timings);

// The files a complete sweep writes in its output folder.
std::vector<std::string> sweep_output_files(const SweepConfig& config);

}  // namespace experiments
