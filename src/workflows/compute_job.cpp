#include "hjzones/compute_job.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/output_file.hpp"
#include "hjzones/progress.hpp"
#include "hjzones/solver_options.hpp"
#include "hjzones/zone_checkpoint.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones {
namespace {

void emit(const std::function<void(const std::string&)>& to, const std::string& line) {
  if (to) to(line);
}

std::string grid_text(const std::vector<Axis>& axes) {
  std::string s;
  for (const Axis& a : axes) s += (s.empty() ? "" : " x ") + std::to_string(a.points);
  return fmt::format("{} = {} points", s, point_count(axes));
}

// "the zone touches the grid boundary at x_R lower (12 nodes), ...: ..." or nothing, from the
// values of `block` (summed over the ranks of `comm`). `closed`: faces that cut nothing off
// (closed_faces, baseline_closed_faces); `differences`: coordinates with faces of their own
// (baseline_difference_axes).
std::optional<std::string> boundary_warning(const Scenario& sc, std::span<const float> v,
                                            const GridBlock& block, SlabComm* comm,
                                            const char* what, const std::vector<GridFace>& closed,
                                            const std::vector<DifferenceAxis>& differences = {}) {
  std::vector<BoundaryContact> contacts =
      boundary_contacts(sc.axes, v, speed_axis_names(sc), closed, block, differences);
  if (comm && comm->ranks() > 1) {  // every face's count, lower and upper, summed
    std::vector<std::string> names;
    for (const Axis& a : sc.axes) names.push_back(a.name);
    for (const DifferenceAxis& d : differences) names.push_back(d.name);
    std::vector<std::int64_t> nodes(2 * names.size(), 0);
    for (const BoundaryContact& c : contacts)
      for (std::size_t k = 0; k < names.size(); ++k)
        if (names[k] == c.axis) nodes[2 * k + (c.upper ? 1 : 0)] = c.nodes;
    comm->sum_all(nodes);
    contacts.clear();
    for (std::size_t f = 0; f < nodes.size(); ++f)
      if (nodes[f] > 0) contacts.push_back({names[f / 2], f % 2 == 1, nodes[f]});
  }
  std::string faces;
  for (const BoundaryContact& c : contacts)
    faces += fmt::format("{}{} {} ({} nodes)", faces.empty() ? "" : ", ", c.axis,
                         c.upper ? "upper" : "lower", c.nodes);
  if (faces.empty()) return std::nullopt;
  return fmt::format(
      "warning: the {} touches the grid boundary at {}: it may be cut off there; widen those "
      "axes",
      what, faces);
}

}  // namespace

void ComputeJob::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("ComputeJob.{} {}", field, why));
  };
  if (scenario.empty()) fail("scenario", "is empty: name a scenario file (TOML)");
  if (out.empty()) fail("out", "is empty: name the zone file to write");
  if (threads) team_size(*threads, "ComputeJob.threads");
  if (collision_times && (*collision_times < 1 || *collision_times > max_sweep_collision_times))
    fail("collision_times",
         fmt::format("must be in [1, {}], got {}", max_sweep_collision_times, *collision_times));
  if (step_limit && !(*step_limit >= 1 && std::isfinite(*step_limit)))
    fail("step_limit", fmt::format("must be a finite number >= 1, got {}", *step_limit));
  if (!(checkpoint_every >= 0 && std::isfinite(checkpoint_every)))
    fail("checkpoint_every",
         fmt::format("must be a finite number of seconds >= 0, got {}", checkpoint_every));
  if (!(memory_per_rank_mib >= 0 && std::isfinite(memory_per_rank_mib)))
    fail("memory_per_rank_mib",
         fmt::format("must be a finite number of MiB >= 0, got {}", memory_per_rank_mib));
}

ComputeJobSummary run_compute_job(const ComputeJob& job, const ComputeJobEvents& all_events) {
  SlabComm* comm = job.comm;
  const int rank = comm ? comm->rank() : 0, ranks = comm ? comm->ranks() : 1;
  // Rank 0 speaks for all; every rank stops when asked.
  ComputeJobEvents events;
  if (rank == 0) events = all_events;
  events.stop_requested = all_events.stop_requested;

  Scenario sc;
  ZoneOptions opt;
  ComputeJobSummary out;
  // The checkpoint lies next to the output (one per rank); the identity ties it to this
  // scenario, these options and, with several ranks, this rank of that many.
  out.checkpoint_path =
      job.out + ".checkpoint" + (ranks > 1 ? fmt::format(".rank{}of{}", rank, ranks) : "");
  std::map<std::string, std::string> identity;
  ZoneCheckpoint resume_from;
  check_on_all_ranks(comm, [&] {
    job.validate();
    sc = load_scenario(job.scenario);
    if (!job.accuracy.empty()) sc.solver.apply(parse_accuracy(job.accuracy));
    if (job.step_limit) sc.solver.step_limit = *job.step_limit;
    if (job.threads) sc.solver.threads = *job.threads;
    if (job.collision_times) sc.sweep_collision_times = *job.collision_times;
    opt.method = job.method;
    opt.baseline = job.baseline;
    opt.on_step = events.on_step;
    opt.stop_requested = events.stop_requested;
    opt.checkpoint_every_seconds = job.checkpoint_every;
    opt.memory_per_rank_bytes = job.memory_per_rank_mib * 1048576.0;
    opt.comm = comm;

    for (const std::string& p : {job.out, out.checkpoint_path})
      if ((rank == 0 || p != job.out) && remove_stale_temporary(p))
        emit(events.warning, fmt::format("removed {}.tmp, left by an interrupted write", p));
    // Everything that could fail at the end is checked before the first step.
    if (rank == 0) check_output_file(job.out, job.out_argument, {job.scenario});
    check_output_file(out.checkpoint_path, "checkpoint", {job.scenario});

    identity = zone_file::identity(sc, opt);
    if (ranks > 1)
      identity["mpi_ranks"] = std::to_string(ranks), identity["mpi_rank"] = std::to_string(rank);
    if (job.resume) {
      resume_from = read_zone_checkpoint(out.checkpoint_path, identity);
      opt.resume = &resume_from;
    }
  });
  if (job.resume) {
    // Every rank's checkpoint from the same step (each was written atomically, at the step all
    // ranks agreed on; a rank killed while writing leaves its previous one).
    std::array<double, 4> when{resume_from.time, -resume_from.time, double(resume_from.sweep_index),
                               -double(resume_from.sweep_index)};
    if (comm) comm->max_all(when);
    check_on_all_ranks(comm, [&] {
      if (when[0] != -when[1] || when[2] != -when[3])
        throw std::invalid_argument(fmt::format(
            "{}: the ranks' checkpoints are from different steps (s = {:.6g} to {:.6g}); delete "
            "them ({}.checkpoint.rank*) or run without --resume",
            out.checkpoint_path, -when[1], when[0], job.out));
    });
    emit(events.message, fmt::format("resuming from {} (phase {}, s = {:.4g})", out.checkpoint_path,
                                     resume_from.phase, resume_from.time));
  }
  // A checkpoint that cannot be written (disk full) costs only the work since the last one:
  // warn and go on.
  opt.on_checkpoint = [&](const ZoneCheckpoint& c) {
    try {
      write_zone_checkpoint(out.checkpoint_path, c, identity);
      out.checkpoint_written = true;
    } catch (const std::exception& e) {
      out.checkpoint_written = false;
      emit(events.warning,
           fmt::format("warning: checkpoint not written, the computation goes on: {}", e.what()));
    }
  };

  emit(events.message,
       fmt::format("{}: {} zone, grid {}, {} + RK{}, method {}{}", job.scenario,
                   maneuver_title(sc.maneuver), grid_text(sc.axes), to_string(sc.solver.scheme),
                   sc.solver.rk_order, to_string(job.method),
                   job.method == ConvolutionMethod::Sweep
                       ? fmt::format(" (K = {})", sc.sweep_collision_times)
                       : ""));
  // Planned with the hooks set: the checkpoints' copies and a resumed state count.
  ZonePlan plan;
  check_on_all_ranks(comm, [&] {
    plan = plan_zone(sc, opt);
    check_zone_plan(plan, sc, opt);
  });
  emit(events.message, indented(plan.report()));
  if (plan.exceeds_available_memory())
    emit(events.warning,
         "warning: the computation may need more memory than is available now; it may swap");

  const ZoneValues z = compute_zone(sc, opt);
  out.zone = z.summary;
  if (z.summary.reason != StopReason::ReachedHorizon) return out;
  emit(events.message, indented(z.summary.report()));
  // Each rank holds its block of the results (z.block); they count the faces together, and
  // write the file together, one after the other.
  if (job.warn_boundary) {
    if (auto w = boundary_warning(sc, z.zone, z.block, comm, "zone", closed_faces(sc)))
      emit(events.warning, *w);
    if (job.baseline)
      if (auto w = boundary_warning(sc, z.baseline, z.block, comm, "baseline zone",
                                    baseline_closed_faces(sc), baseline_difference_axes(sc)))
        emit(events.warning, *w);
  }
  write_zone_file(job.out, sc, job.scenario, opt, z);
  out.written = true;
  std::filesystem::remove(out.checkpoint_path);
  emit(events.message, fmt::format("  wrote {}", job.out));
  return out;
}

}  // namespace hjzones
