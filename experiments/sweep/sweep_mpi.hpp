#pragma once
// Sweeps over MPI ranks (optional build, -DMACDEC_WITH_MPI=ON). Rank 0 validates the config,
// claims the output folder and hands out cells one at a time (dynamic scheduling: cells differ
// in cost by orders of magnitude); every other rank runs the cells it is given with its own
// thread pool and sends each record back; rank 0 appends it at once, and writes the same
// outputs as a single-process sweep. A rank that dies loses only its cell in flight: the next
// run of the same command resumes from the records.
#include "experiments/sweep/sweep_runner.hpp"

namespace experiments {

// True when this process was started by an MPI launcher (mpirun, srun) with more than one rank.
bool launched_under_mpi();

// Every rank calls this with the same config and options; only rank 0's outcome is complete.
// With a single rank it is run_sweep.
SweepOutcome run_sweep_mpi(const SweepConfig& config, const SweepOptions& options, int& rank);

}  // namespace experiments
