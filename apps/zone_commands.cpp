#include "zone_commands.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hjzones/compute_job.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/progress.hpp"
#include "hjzones/quantise.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/tightness.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"
#include "plot_command.hpp"

namespace hjzones::cli {
namespace {

// The faces of the box on which `v` has nodes inside the set, short: "x_R, y_C, psi_E lower" (an
// axis alone: both of its faces), or "none". `closed`: faces that cut nothing off
// (closed_faces, baseline_closed_faces); `differences`: the baseline's reduced coordinates'.
std::string faces_summary(const Scenario& sc, std::span<const float> v,
                          const std::vector<GridFace>& closed,
                          const std::vector<DifferenceAxis>& differences = {}) {
  const std::vector<BoundaryContact> c =
      boundary_contacts(sc.axes, v, speed_axis_names(sc), closed, std::nullopt, differences);
  std::string out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool both = i + 1 < c.size() && c[i + 1].axis == c[i].axis;
    out += fmt::format("{}{}{}", out.empty() ? "" : ", ", c[i].axis,
                       both ? "" : (c[i].upper ? " upper" : " lower"));
    i += both;
  }
  return out.empty() ? "none" : out;
}

}  // namespace

int run_compute(const ComputeRequest& req) {
  std::unique_ptr<ProgressBar> bar;
  std::string phase;
  ComputeJobEvents events;
  events.message = [&](const std::string& line) {
    if (bar) bar->finish();
    fmt::print("{}\n", line);
    std::fflush(stdout);  // the plan's line says the solve (and its Ctrl-C handling) has begun
  };
  events.warning = [&](const std::string& line) {
    if (bar) bar->finish();
    fmt::print(stderr, "hjzones: {}\n", line);
  };
  events.on_step = [&](const std::string& p, const StepInfo& s) {
    if (p != phase) bar = std::make_unique<ProgressBar>(p, !req.quiet), phase = p;
    bar->update(s);
  };
  events.stop_requested = install_interrupt_handler();
  const ComputeJobSummary s = run_compute_job(req.job, events);
  bar.reset();
  if (s.written) return 0;
  const int sig = interrupt_signal();
  const int rc = s.zone.reason == StopReason::Interrupted ? 128 + (sig ? sig : SIGINT) : 1;
  if (!reporting_rank(req.job.comm)) return rc;  // rank 0 says it for all
  fmt::print(stderr, "hjzones: stopped early ({}); {} not written{}\n", to_string(s.zone.reason),
             req.job.out,
             s.checkpoint_written ? "; continue with --resume"
                                  : ", and the checkpoint could not be written either");
  return rc;
}

int run_query(const QueryRequest& req) {
  QueryCsvOptions o;
  o.margin = req.margin, o.threads = req.threads;
  if (req.dataset == "both")
    o.datasets = {ZoneDataset::Zone, ZoneDataset::Baseline};
  else
    o.datasets = {parse_zone_dataset(req.dataset)};
  if (req.out != "-") check_output_file(req.out, "--out", {req.zone, req.states});
  const std::int64_t n = query_csv(Zone(req.zone), req.states, req.out, o);
  if (req.out != "-") fmt::print("wrote {} ({} states)\n", req.out, n);
  return 0;
}

int run_export(const ExportRequest& req) {
  const QuantiseSummary s =
      export_quantised_zone(req.zone, req.out, {req.bits, req.scale, req.max_growth});
  fmt::print("{}", s.report());
  return 0;
}

int run_volume(const std::vector<std::string>& files) {
  fmt::print("{:<32} {:>8} {:>10} {:>10} {:>8} {:>8} {:>8} {:>8}\n", "zone file", "margin", "zone",
             "baseline", "ratio", "start", "raw", "raw st.");
  int rc = 0;
  for (const std::string& file : files) {
    const ZoneFileVolume v = read_zone_volume(file);
    for (const auto& [dataset, bad] :
         {std::pair{zone_file::value_dataset, v.zone_non_finite},
          std::pair{zone_file::baseline_dataset, v.baseline_non_finite}})
      if (bad) {
        fmt::print(stderr,
                   "hjzones: error: {}: dataset '{}' holds {} non-finite values of {}; its volume "
                   "is undefined\n",
                   file, dataset, bad, v.points);
        rc = 1;
      }
    auto number = [](const ValueMargin& m) {
      return m.per_clearance == 0 ? fmt::format("{:.2f}", m.uniform)
                                  : fmt::format("{:.2f}+{:.2g}c", m.uniform, m.per_clearance);
    };
    const std::string margin = v.has_baseline && v.baseline_value_margin != v.value_margin
                                   ? number(v.value_margin) + "/" + number(v.baseline_value_margin)
                                   : number(v.value_margin) + " m";
    if (!v.has_baseline) {
      fmt::print("{:<32} {:>8} {:>9.2f}% {:>10} {:>8} {:>8} {:>8} {:>8}\n", file, margin,
                 100 * v.zone, "-", "-", "-", "-", "-");
      continue;
    }
    auto ratio = [](double z, double b) {
      return fmt::format("{:.1f}%", b > 0 || std::isnan(b) ? 100 * z / b : 0.0);
    };
    fmt::print("{:<32} {:>8} {:>9.2f}% {:>9.2f}% {:>8} {:>8} {:>8} {:>8}\n", file, margin,
               100 * v.zone, 100 * v.baseline, ratio(v.zone, v.baseline),
               ratio(v.zone_start, v.baseline_start), ratio(v.zone_raw, v.baseline_raw),
               ratio(v.zone_start_raw, v.baseline_start_raw));
  }
  fmt::print(
      "(margin: the zone's value margin, and the baseline's after a / where it has its own; a+bc: "
      "a local margin, b m more per m of clearance c between the vehicles; zone, "
      "baseline: fractions of the grid's nodes with V <= 0, each lowered by its margin; ratio = "
      "zone / baseline, as in the paper's Table II; start: the same on the "
      "maneuver's start slice, psi_E = 0 and y_E = 0 in the lane frame, V interpolated there; "
      "raw, raw st.: both ratios without the margins)\n");
  return rc;
}

// Trials of the demo's verification line: about 10 s per demo zone on two cores.
constexpr int demo_verification_trials = 2000;
// States of the demo's tightness line: about 3 s per demo zone on two cores.
constexpr int demo_tightness_states = 300;

int run_zone_demo(const std::string& scenario_dir, const std::string& out_dir, int threads,
                  bool quiet) {
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path sd(scenario_dir), od(out_dir);
  struct Item {
    const char* name;
    PlotRequest plot;
  };
  const std::vector<Item> items = {
      {"lane_change_demo",
       {"", {"x_R", "y_C"}, {"y_E=0", "psi_E=0", "psi_C=0", "v_E=10", "v_C=10"}, ""}},
      {"turn90_demo", {"", {"x_R", "y_R"}, {"psi_E=0", "psi_C=3.14159265", "v_E=8", "v_C=8"}, ""}},
      {"emergency_stop_demo",
       {"", {"x_R", "y_C"}, {"y_E=0", "psi_E=0", "psi_C=0", "v_E=7.5", "v_C=7.5"}, ""}}};
  for (const Item& it : items) {
    ComputeRequest req;
    req.job.scenario = (sd / (std::string(it.name) + ".toml")).string();
    req.job.baseline = true;
    req.job.threads = threads;
    req.job.warn_boundary = false;  // said once, under the volume table
    req.job.out = (od / (std::string(it.name) + ".h5")).string();
    req.job.out_argument = "--out";
    req.quiet = quiet;
    if (const int rc = run_compute(req)) return rc;
  }
  fmt::print("\n");
  std::vector<std::string> files;
  for (const Item& it : items) files.push_back((od / (std::string(it.name) + ".h5")).string());
  run_volume(files);
  fmt::print("paper (7D lane change / 6D turn, RTX 3090): 30.3 % / 24.0 %; no emergency stop\n");
  // A demo box is smaller than the zone: collisions are possible from beyond it within the
  // horizon, and the volumes count the part inside.
  fmt::print("box faces the sets reach (cut off there: the volumes count the part inside):\n");
  std::vector<Zone> zones;
  for (const std::string& file : files) {
    const ZoneFile& z = zones.emplace_back(file).file();
    fmt::print("  {:<36} zone: {}; baseline: {}\n", file,
               faces_summary(z.scenario, z.zone, closed_faces(z.scenario)),
               faces_summary(z.scenario, z.baseline, baseline_closed_faces(z.scenario),
                             baseline_difference_axes(z.scenario)));
  }
  fmt::print("\n");
  // A short run of the paper's completeness protocol on each zone (hjzones verify runs it whole).
  VerifyOptions check;
  check.trials = demo_verification_trials;
  check.threads = threads;
  fmt::print(
      "verification, the paper's protocol on {} initial states per zone (collide and "
      "complete, yet outside the zone: a false negative):\n",
      check.trials);
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string& file = files[i];
    const VerifySummary v = verify_zone(zones[i], check).summary;
    const ZoneFile& zone = zones[i].file();
    const std::int64_t fn = v.counts[int(TrialClass::FalseNegative)];
    fmt::print("  {:<36} {} trials, {} false negatives ({:.2f} %){}; value margin {}\n", file,
               v.trials, fn, 100.0 * double(fn) / double(v.trials),
               fn ? fmt::format(", the largest at zone value {:.2f}", v.false_negative_max) : "",
               zone.value_margin.per_clearance == 0
                   ? zone.value_margin.describe()
                   : fmt::format("{} ({:.2f} m at contact, {:.2f} m at the box's farthest corner)",
                                 zone.value_margin.describe(), zone.value_margin.uniform,
                                 zone.value_margin.at(largest_clearance(zone.scenario))));
  }
  fmt::print("\n");
  // And how much of each zone a collision is shown to be possible from (hjzones tightness).
  TightnessOptions inside;
  inside.states = demo_tightness_states;
  inside.threads = threads;
  fmt::print(
      "tightness, the two-player search from {} states drawn inside each zone (a collision "
      "found along a path inside the box: the state belongs in any complete zone):\n",
      inside.states);
  for (std::size_t i = 0; i < files.size(); ++i) {
    const TightnessSummary t = measure_tightness(zones[i], inside).summary;
    fmt::print(
        "  {:<36} a collision from {} of {} ({:.1f} %, at least {:.1f} %); the margin "
        "adds {:.1f} points, at least {:.1f} of them needed\n",
        files[i], t.witnessed, t.states, 100 * t.witnessed_share(), 100 * t.witnessed_lower_bound(),
        100 * t.margin_added(), 100 * t.margin_needed());
  }
  fmt::print("\n");
  for (Item it : items) {
    it.plot.file = (od / (std::string(it.name) + ".h5")).string();
    it.plot.out = (od / (std::string(it.name) + ".png")).string();
    if (const int rc = run_plot(it.plot)) return rc;
  }
  return 0;
}

}  // namespace hjzones::cli

namespace hjzones::cli {

Command add_compute_command(CLI::App& app, SlabComm* ranks) {
  auto req = std::make_shared<ComputeRequest>();
  req->job.comm = ranks;
  auto method = std::make_shared<std::string>("fused");
  ComputeJob& job = req->job;
  job.out_argument = "--out";
  CLI::App* compute = app.add_subcommand("compute", "compute a maneuver zone from a scenario");
  compute->add_option("SCENARIO", job.scenario, "scenario file (TOML)")->required();
  compute->add_option("--method", *method, "fused (one solve, default) | sweep (K solves)");
  compute
      ->add_option("--collision-times", job.collision_times,
                   "K of --method sweep (default: the scenario's sweep_collision_times)")
      ->check(CLI::Range(1, max_sweep_collision_times));
  compute->add_flag("--baseline", job.baseline, "also compute the zone without the maneuver");
  compute->add_option("--accuracy", job.accuracy,
                      "preset replacing the scenario's solver.accuracy: low | medium | high | "
                      "very_high");
  compute->add_option("--threads", job.threads, "OpenMP threads (0: all; default: scenario's)")
      ->check(threads_check());
  compute
      ->add_option("--step-limit", job.step_limit,
                   "refuse a solve needing more steps than this (default: the scenario's "
                   "solver.step_limit, 100000)")
      ->check(number_check("--step-limit", 1, false));
  compute->add_flag("--quiet", req->quiet, "no progress bar");
  compute
      ->add_option("--checkpoint-every", job.checkpoint_every,
                   "seconds between checkpoints to OUT.checkpoint (default 300; 0: only on "
                   "Ctrl-C)")
      ->check(number_check("--checkpoint-every", 0, false));
  compute->add_flag("--resume", job.resume, "continue from OUT.checkpoint");
  compute
      ->add_option("--memory-per-rank", job.memory_per_rank_mib,
                   "refuse, before the first step, a plan needing more MiB than this on a rank "
                   "(or the one process); default: the machine's memory only")
      ->check(number_check("--memory-per-rank", 0, false));
  compute->add_option("--out", job.out, "zone file to write (HDF5)")->required();
  return {compute, [req, method] {
            req->job.method = parse_method(*method);
            return run_compute(*req);
          }};
}

Command add_volume_command(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* volume = app.add_subcommand("volume", "zone and baseline volumes and their ratio");
  volume->add_option("ZONE", *files, "zone files (HDF5)")->required();
  return {volume, [files] { return run_volume(*files); }};
}

Command add_query_command(CLI::App& app) {
  auto q = std::make_shared<QueryRequest>();
  CLI::App* query = app.add_subcommand(
      "query", "the zone's value and verdict (inside, outside, off_grid) at the states of a CSV");
  query->add_option("ZONE", q->zone, "zone file (HDF5)")->required();
  query->add_option("STATES", q->states, "CSV file, a header naming the zone's axes")->required();
  query->add_option("--out", q->out, "CSV file to write (default -: standard output)");
  query->add_option("--dataset", q->dataset, "zone (default) | baseline | both");
  query->add_option("--margin", q->margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  query->add_option("--threads", q->threads, "threads (0: all)")->check(threads_check());
  return {query, [q] { return run_query(*q); }};
}

Command add_export_command(CLI::App& app) {
  auto ex = std::make_shared<ExportRequest>();
  CLI::App* exp = app.add_subcommand(
      "export", "a compact zone file: values as 8- or 16-bit codes, rounded towards the inside");
  exp->add_option("ZONE", ex->zone, "zone file (HDF5)")->required();
  exp->add_option("--out", ex->out, "the compact zone file")->required();
  exp->add_option("--bits", ex->bits, "8 or 16 (default 16)");
  exp->add_option("--scale", ex->scale,
                  "m: codes evenly spaced in asinh(V / scale), finest near 0 (default 1)")
      ->check(number_check("--scale", 0, true));
  exp->add_option("--max-growth", ex->max_growth,
                  "fail if the compact zone holds more nodes than the float one by more than "
                  "this share (default 0.01)")
      ->check(number_check("--max-growth", 0, false));
  return {exp, [ex] { return run_export(*ex); }};
}

Command add_demo_command(CLI::App& app) {
  auto f = std::make_shared<DemoFlags>();
  auto scenarios = std::make_shared<std::string>("scenarios");
  CLI::App* demo = app.add_subcommand(
      "demo", "the main job: demo lane-change, turn and emergency-stop zones, table, pictures");
  demo->add_option("--scenarios", *scenarios, "folder with the *_demo.toml scenarios");
  add_demo_flags(demo, *f);
  return {demo,
          [f, scenarios] { return run_zone_demo(*scenarios, f->out_dir, f->threads, f->quiet); }};
}

}  // namespace hjzones::cli
