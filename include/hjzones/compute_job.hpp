// Computing a zone file from a scenario file: the one workflow behind `hjzones compute` and
// Python's `hjzones.compute`. Every check that could fail at the end (the output path, the
// checkpoint beside it, the plan's memory and steps) is made before the first step; progress,
// stop on request, checkpoints and resume are the caller's through ComputeJobEvents; the file
// is written atomically, and the checkpoint removed once it is.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "hjzones/zones.hpp"

namespace hjzones {

// What to compute and how; the defaults are those of `hjzones compute`.
struct ComputeJob {
  std::string scenario;  // the scenario file (TOML)
  std::string out;       // the zone file to write (HDF5); its checkpoint is OUT.checkpoint
  ConvolutionMethod method = ConvolutionMethod::Fused;
  bool baseline = false;               // also compute the zone without the maneuver
  std::optional<int> threads;          // OpenMP threads (0: all); default: the scenario's
  std::optional<int> collision_times;  // K of the sweep; default: the scenario's
  std::optional<double> step_limit;    // default: the scenario's solver.step_limit
  std::string accuracy;  // a preset replacing the scenario's scheme, RK order and CFL; "": none
  bool warn_boundary = true;         // warn where the zone or baseline touches a face of the box
  double checkpoint_every = 300;     // s of wall time between checkpoints; 0: only when stopped
  double memory_per_rank_mib = 0;    // > 0: refuse a plan needing more on a rank (MiB)
  bool resume = false;               // continue from OUT.checkpoint
  std::string out_argument = "out";  // how errors name `out` (the command line: "--out")
  // The ranks of a distributed computation (slab.hpp, mpi_comm.hpp): every rank runs the job;
  // rank 0 reports; the ranks write OUT together, each its own planes (write_zone_file), and
  // each its own checkpoint, OUT.checkpoint.rank0of4 and so on. Every check is made on all
  // ranks at once (RanksRefused). Null: one process.
  SlabComm* comm = nullptr;

  // Throws std::invalid_argument naming the field ("ComputeJob.FIELD") and its constraint.
  void validate() const;
};

// The caller's side of a run; every member may be empty.
struct ComputeJobEvents {
  // A line for the user, in order: resuming, the job's heading, the plan, the summary, the file
  // written (`hjzones compute` prints them on standard output).
  std::function<void(const std::string&)> message;
  // A line of warning: a leftover temporary removed, memory that may not suffice, a checkpoint
  // not written (the computation goes on), a zone touching a face of the box.
  std::function<void(const std::string&)> warning;
  std::function<void(const std::string& phase, const StepInfo&)> on_step;
  // Set by the caller to stop at the end of the current step, leaving a checkpoint.
  const std::atomic<bool>* stop_requested = nullptr;
};

struct ComputeJobSummary {
  ZoneSummary zone;                // zone.reason: ReachedHorizon when the file was written
  bool written = false;            // OUT holds the new zone file
  bool checkpoint_written = true;  // the last checkpoint due was written (none due: true)
  std::string checkpoint_path;     // OUT.checkpoint (with several ranks: this rank's)
};

// Runs the job. Throws std::invalid_argument (RanksRefused with several ranks), before any step,
// for a bad job, scenario, output path or plan; a stopped run (reason Interrupted, or the step
// limit of a phase) returns with `written` false and, if `checkpoint_written`, a checkpoint to
// resume from.
ComputeJobSummary run_compute_job(const ComputeJob& job, const ComputeJobEvents& events = {});

}  // namespace hjzones
