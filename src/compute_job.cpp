#include "hjzones/compute_job.hpp"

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

// "the zone touches the grid boundary at x_R lower (12 nodes), ...: ..." or nothing. `closed`:
// faces that cut nothing off (closed_faces, baseline_closed_faces).
std::optional<std::string> boundary_warning(const Scenario& sc, std::span<const float> v,
                                            const char* what, const std::vector<GridFace>& closed) {
  std::string faces;
  for (const BoundaryContact& c : boundary_contacts(sc.axes, v, speed_axis_names(sc), closed))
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
}

ComputeJobSummary run_compute_job(const ComputeJob& job, const ComputeJobEvents& events) {
  job.validate();
  Scenario sc = load_scenario(job.scenario);
  if (!job.accuracy.empty()) sc.solver.apply(parse_accuracy(job.accuracy));
  if (job.step_limit) sc.solver.step_limit = *job.step_limit;
  if (job.threads) sc.solver.threads = *job.threads;
  if (job.collision_times) sc.sweep_collision_times = *job.collision_times;
  ZoneOptions opt;
  opt.method = job.method;
  opt.baseline = job.baseline;
  opt.on_step = events.on_step;
  opt.stop_requested = events.stop_requested;
  opt.checkpoint_every_seconds = job.checkpoint_every;

  ComputeJobSummary out;
  // The checkpoint lies next to the output; the identity ties it to this scenario and options.
  out.checkpoint_path = job.out + ".checkpoint";
  for (const std::string& p : {job.out, out.checkpoint_path})
    if (remove_stale_temporary(p))
      emit(events.warning, fmt::format("removed {}.tmp, left by an interrupted write", p));
  // Everything that could fail at the end is checked before the first step.
  check_output_file(job.out, job.out_argument, {job.scenario});
  check_output_file(out.checkpoint_path, "checkpoint", {job.scenario});

  const std::map<std::string, std::string> identity = zone_file::identity(sc, opt);
  ZoneCheckpoint resume_from;
  if (job.resume) {
    resume_from = read_zone_checkpoint(out.checkpoint_path, identity);
    opt.resume = &resume_from;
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
  const ZonePlan plan = plan_zone(sc, opt);
  check_zone_plan(plan, sc, opt);
  emit(events.message, indented(plan.report()));
  if (plan.exceeds_available_memory())
    emit(events.warning,
         "warning: the computation may need more memory than is available now; it may swap");

  const ZoneValues z = compute_zone(sc, opt);
  out.zone = z.summary;
  if (z.summary.reason != StopReason::ReachedHorizon) return out;
  emit(events.message, indented(z.summary.report()));
  if (job.warn_boundary) {
    if (auto w = boundary_warning(sc, z.zone, "zone", closed_faces(sc))) emit(events.warning, *w);
    if (job.baseline)
      if (auto w = boundary_warning(sc, z.baseline, "baseline zone", baseline_closed_faces(sc)))
        emit(events.warning, *w);
  }
  write_zone_file(job.out, sc, job.scenario, opt, z);
  out.written = true;
  std::filesystem::remove(out.checkpoint_path);
  emit(events.message, fmt::format("  wrote {}", job.out));
  return out;
}

}  // namespace hjzones
