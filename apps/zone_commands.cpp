#include "zone_commands.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "hjzones/compute_job.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/progress.hpp"
#include "hjzones/quantise.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"
#include "plot_command.hpp"

namespace hjzones::cli {
namespace {

// The faces of the box on which `v` has nodes inside the set, short: "x_R, y_C, psi_E lower" (an
// axis alone: both of its faces), or "none". `closed`: faces that cut nothing off
// (closed_faces, baseline_closed_faces).
std::string faces_summary(const Scenario& sc, std::span<const float> v,
                          const std::vector<GridFace>& closed) {
  const std::vector<BoundaryContact> c =
      boundary_contacts(sc.axes, v, speed_axis_names(sc), closed);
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
  fmt::print(stderr, "hjzones: stopped early ({}); {} not written{}\n", to_string(s.zone.reason),
             req.job.out,
             s.checkpoint_written ? "; continue with --resume"
                                  : ", and the checkpoint could not be written either");
  const int sig = interrupt_signal();
  return s.zone.reason == StopReason::Interrupted ? 128 + (sig ? sig : SIGINT) : 1;
}

void remove_stale_temporaries(const std::vector<std::string>& paths) {
  for (const std::string& p : paths)
    if (remove_stale_temporary(p))
      fmt::print(stderr, "hjzones: removed {}.tmp, left by an interrupted write\n", p);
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
    const std::string margin =
        v.has_baseline && v.baseline_value_margin != v.value_margin
            ? fmt::format("{:.2f}/{:.2f}", v.value_margin, v.baseline_value_margin)
            : fmt::format("{:.2f} m", v.value_margin);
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
      "(margin: the zone's value margin, and the baseline's after a / where it has its own; zone, "
      "baseline: fractions of the grid's nodes with V <= 0, each lowered by its margin; ratio = "
      "zone / baseline, as in the paper's Table II; start: the same on the "
      "maneuver's start slice, psi_E = 0 and y_E = 0 in the lane frame, V interpolated there; "
      "raw, raw st.: both ratios without the margins)\n");
  return rc;
}

// Trials of the demo's verification line: about 10 s per demo zone on two cores.
constexpr int demo_verification_trials = 2000;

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
  std::vector<ZoneFile> zones;
  for (const std::string& file : files) {
    zones.push_back(read_zone_file(file));
    const ZoneFile& z = zones.back();
    fmt::print("  {:<36} zone: {}; baseline: {}\n", file,
               faces_summary(z.scenario, z.zone, closed_faces(z.scenario)),
               faces_summary(z.scenario, z.baseline, baseline_closed_faces(z.scenario)));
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
    const ZoneFile& zone = zones[i];
    const VerifySummary v = verify_zone(zone, check).summary;
    const std::int64_t fn = v.counts[int(TrialClass::FalseNegative)];
    fmt::print("  {:<36} {} trials, {} false negatives ({:.2f} %){}; value margin {:.2f} m\n", file,
               v.trials, fn, 100.0 * double(fn) / double(v.trials),
               fn ? fmt::format(", the largest at zone value {:.2f}", v.false_negative_max) : "",
               zone.value_margin);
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
