#include "zone_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>

#include <fmt/format.h>

#include "hjzones/progress.hpp"
#include "hjzones/resources.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone_checkpoint.hpp"
#include "plot_command.hpp"

namespace hjzones::cli {
namespace {

const std::vector<std::string> speed_axes = {"v_E", "v_C"};

void warn_boundary(const std::vector<Axis>& axes, std::span<const float> v, const char* what) {
  std::string faces;
  for (const BoundaryContact& c : boundary_contacts(axes, v, speed_axes))
    faces += fmt::format("{}{} {} ({} nodes)", faces.empty() ? "" : ", ", c.axis,
                         c.upper ? "upper" : "lower", c.nodes);
  if (!faces.empty())
    fmt::print(stderr,
               "hjzones: warning: the {} touches the grid boundary at {}: it may be cut off "
               "there; widen those axes\n",
               what, faces);
}

std::string grid_text(const std::vector<Axis>& axes) {
  std::string s;
  for (const Axis& a : axes) s += (s.empty() ? "" : " x ") + std::to_string(a.points);
  return fmt::format("{} = {} points", s, point_count(axes));
}

}  // namespace

int run_compute(const ComputeRequest& req) {
  Scenario sc = load_scenario(req.scenario);
  if (!req.accuracy.empty()) sc.solver.apply(parse_accuracy(req.accuracy));
  ZoneOptions opt = zone_options(sc);
  opt.method = req.method;
  opt.baseline = req.baseline;
  if (req.threads >= 0) opt.solver.threads = req.threads;
  if (req.collision_times >= 0) opt.sweep_collision_times = req.collision_times;
  std::unique_ptr<ProgressBar> bar;
  std::string phase;
  opt.on_step = [&](const std::string& p, const StepInfo& s) {
    if (p != phase) bar = std::make_unique<ProgressBar>(p, !req.quiet), phase = p;
    bar->update(s);
  };
  opt.stop_requested = install_interrupt_handler();
  // Checkpoints next to the output; the identity ties one to this scenario and these options.
  const std::string checkpoint_path = req.out + ".checkpoint";
  const std::map<std::string, std::string> identity = {
      {"scenario", sc.text},
      {"method", std::string(to_string(req.method))},
      {"baseline", req.baseline ? "yes" : "no"},
      {"sweep_collision_times", std::to_string(opt.sweep_collision_times)},
      {"solver", fmt::format("{} RK{} CFL {}", to_string(sc.solver.scheme), sc.solver.rk_order,
                             sc.solver.cfl)},
      {"program_version", "hjzones " HJZONES_VERSION}};
  ZoneCheckpoint resume_from;
  if (req.resume) {
    resume_from = read_zone_checkpoint(checkpoint_path, identity);
    opt.resume = &resume_from;
    fmt::print("resuming from {} (phase {}, s = {:.4g})\n", checkpoint_path, resume_from.phase,
               resume_from.time);
  }
  opt.checkpoint_every_seconds = req.checkpoint_every;
  opt.on_checkpoint = [&](const ZoneCheckpoint& c) {
    write_zone_checkpoint(checkpoint_path, c, identity);
  };

  fmt::print(
      "{}: {} zone, grid {}, {} + RK{}, method {}{}\n", req.scenario,
      sc.maneuver == Maneuver::LaneChange ? "lane change" : "90-degree turn", grid_text(sc.axes),
      to_string(sc.solver.scheme), sc.solver.rk_order, to_string(req.method),
      req.method == ConvolutionMethod::Sweep ? fmt::format(" (K = {})", opt.sweep_collision_times)
                                             : "");
  std::fflush(stdout);  // the line says the solve (and its Ctrl-C handling) has begun
  const ZoneValues z = compute_zone(sc, opt);
  bar.reset();
  const ZoneSummary& s = z.summary;
  if (s.reason != StopReason::ReachedHorizon) {
    fmt::print(stderr, "hjzones: stopped early ({}); {} not written; continue with --resume\n",
               to_string(s.reason), req.out);
    return s.reason == StopReason::Interrupted ? 130 : 1;
  }
  fmt::print("  ego value: {} steps, {:.2f} s; zone: {} solve(s), {} steps, {:.2f} s", s.ego.steps,
             s.ego.wall_seconds, s.zone_solves, s.zone.steps, s.zone.wall_seconds);
  if (req.baseline)
    fmt::print("; baseline: {} steps, {:.2f} s", s.baseline.steps, s.baseline.wall_seconds);
  fmt::print("\n  total {:.2f} s, peak memory {:.1f} MiB\n", s.wall_seconds,
             peak_resident_bytes() / 1048576.0);
  warn_boundary(sc.axes, z.zone, "zone");
  if (req.baseline) warn_boundary(sc.axes, z.baseline, "baseline zone");

  ValueFileContents h;
  h.axes = sc.axes;
  h.time = sc.horizon;
  h.attributes = {{"scenario", sc.text},
                  {"scenario_file", req.scenario},
                  {"maneuver", sc.maneuver == Maneuver::LaneChange ? "lane_change" : "turn"},
                  {"method", std::string(to_string(req.method))},
                  {"sweep_collision_times", std::to_string(opt.sweep_collision_times)},
                  {"scheme", std::string(to_string(sc.solver.scheme))},
                  {"rk_order", std::to_string(sc.solver.rk_order)},
                  {"cfl", fmt::format("{}", sc.solver.cfl)},
                  {"dissipation", std::string(to_string(sc.solver.dissipation))},
                  {"wall_seconds", fmt::format("{:.3f}", s.wall_seconds)},
                  {"program_version", "hjzones " HJZONES_VERSION}};
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{"value", z.zone}};
  if (req.baseline) arrays.emplace_back("baseline", z.baseline);
  write_value_file(req.out, h, arrays);
  std::filesystem::remove(checkpoint_path);
  fmt::print("  wrote {}\n", req.out);
  return 0;
}

int run_volume(const std::vector<std::string>& files) {
  fmt::print("{:<32} {:>10} {:>10} {:>8}\n", "zone file", "zone", "baseline", "ratio");
  for (const std::string& file : files) {
    const ValueFileContents h = read_value_file_header(file);
    const double zone = zone_fraction(read_value_dataset(file, "value"));
    const bool has_base =
        std::find(h.datasets.begin(), h.datasets.end(), "baseline") != h.datasets.end();
    if (!has_base) {
      fmt::print("{:<32} {:>9.2f}% {:>10} {:>8}\n", file, 100 * zone, "-", "-");
      continue;
    }
    const double base = zone_fraction(read_value_dataset(file, "baseline"));
    fmt::print("{:<32} {:>9.2f}% {:>9.2f}% {:>7.1f}%\n", file, 100 * zone, 100 * base,
               base > 0 ? 100 * zone / base : 0.0);
  }
  fmt::print(
      "(fractions of the grid's nodes with V <= 0; ratio = zone / baseline, as in the "
      "paper's Table II)\n");
  return 0;
}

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
      {"turn90_demo", {"", {"x_R", "y_R"}, {"psi_E=0", "psi_C=3.14159265", "v_E=8", "v_C=8"}, ""}}};
  for (const Item& it : items) {
    ComputeRequest req;
    req.scenario = (sd / (std::string(it.name) + ".toml")).string();
    req.baseline = true;
    req.threads = threads;
    req.quiet = quiet;
    req.out = (od / (std::string(it.name) + ".h5")).string();
    if (const int rc = run_compute(req)) return rc;
  }
  fmt::print("\n");
  std::vector<std::string> files;
  for (const Item& it : items) files.push_back((od / (std::string(it.name) + ".h5")).string());
  run_volume(files);
  fmt::print("paper (7D lane change / 6D turn, RTX 3090): 30.3 % / 24.0 %\n\n");
  for (Item it : items) {
    it.plot.file = (od / (std::string(it.name) + ".h5")).string();
    it.plot.out = (od / (std::string(it.name) + ".png")).string();
    if (const int rc = run_plot(it.plot)) return rc;
  }
  return 0;
}

}  // namespace hjzones::cli
