#include "bench_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/chart.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/resources.hpp"
#include "hjzones/zones.hpp"

namespace hjzones::cli {
namespace {

// The scenario's grid with every axis but x_R (the contiguous one, kept for its vector-friendly
// length) scaled by the same factor, so that the grid has about `fraction` of the points.
std::vector<Axis> scaled_axes(const std::vector<Axis>& axes, double fraction) {
  std::vector<Axis> out = axes;
  const double f = std::pow(fraction, 1.0 / double(axes.size() - 1));
  for (std::size_t k = 1; k < out.size(); ++k)
    out[k].points = std::max(std::min(5, axes[k].points), int(std::lround(axes[k].points * f)));
  return out;
}

// Bytes moved from memory per point update, a model: each stage reads its input, its RK base
// and the previous values where they are distinct arrays, and writes its output (twice if that
// is a fresh array: write-allocate); RK1-3 average to 3, 3 and 10/3 arrays of 4 B. Plus, for
// each slow axis whose stencil window (2g + 1 lines, stride apart) is larger than the cache
// share of a thread, 2g lines read again from memory.
double modelled_bytes(const Scenario& sc, double cache_bytes, int threads) {
  std::vector<Axis> stored;
  for (int k : joint_storage_order(sc.maneuver)) stored.push_back(sc.axes[k]);
  const std::vector<std::int64_t> strides = row_major_strides(stored);
  const int g = ghost_width(sc.solver.scheme);
  double arrays = sc.solver.rk_order == 3 ? 10.0 / 3 : 3.0;
  for (std::size_t k = 0; k + 1 < stored.size(); ++k)
    if ((2.0 * g + 1) * double(strides[k]) * 4 > cache_bytes / threads) arrays += 2 * g;
  return 4 * arrays;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::int64_t points;
  double step_seconds, updates_per_second, bytes, projected, peak_mib;
  int projected_steps;
};

Row run_row(Scenario sc, int threads, int steps, double cache_bytes) {
  sc.solver.threads = threads;
  ZoneOptions opt;
  opt.joint_max_steps = steps;
  std::vector<double> stamps;
  opt.on_step = [&](const std::string& phase, const StepInfo&) {
    if (phase == "zone")
      stamps.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count());
  };
  const ZoneValues z = compute_zone(sc, opt);
  std::vector<double> durations;
  for (std::size_t i = 1; i < stamps.size(); ++i) durations.push_back(stamps[i] - stamps[i - 1]);
  if (durations.empty()) throw std::runtime_error("bench: the zone solve took fewer than 2 steps");
  Row r;
  r.points = point_count(sc.axes);
  r.step_seconds = median(durations);
  r.updates_per_second = double(r.points) * sc.solver.rk_order / r.step_seconds;
  r.bytes = modelled_bytes(sc, cache_bytes, threads);
  r.projected_steps = int(std::ceil(sc.horizon / z.summary.zone.dt - 1e-9));
  r.projected = r.step_seconds * r.projected_steps;
  r.peak_mib = double(peak_resident_bytes()) / 1048576.0;
  return r;
}

std::string shape(const std::vector<Axis>& axes) {
  std::string s;
  for (const Axis& a : axes) s += (s.empty() ? "" : "x") + std::to_string(a.points);
  return s;
}

// The Godunov flux's time per step over each Lax-Friedrichs flux's on the same grid, scheme and
// threads (a regression of the Godunov kernel shows here first: both fluxes share the stencils).
void print_flux_ratios(const std::map<std::string, std::map<Dissipation, double>>& by_flux) {
  bool header = false;
  for (const auto& [row, steps] : by_flux)
    for (const Dissipation lf : {Dissipation::GlobalLF, Dissipation::LocalLF}) {
      if (!steps.contains(Dissipation::Godunov) || !steps.contains(lf)) continue;
      if (!header)
        fmt::print(
            "\n| grid | scheme | threads | against | Godunov / Lax-Friedrichs, time per step "
            "|\n|---|---|---|---|---|\n");
      header = true;
      fmt::print("{} {} | {:.2f} |\n", row, to_string(lf),
                 steps.at(Dissipation::Godunov) / steps.at(lf));
    }
}

}  // namespace

int run_bench(const BenchRequest& req) {
  if (req.steps < 3) throw std::invalid_argument("bench: --steps must be >= 3");
  for (double f : req.fractions)
    if (!(f > 0 && f <= 1)) throw std::invalid_argument("bench: --fractions must be in (0, 1]");
  for (int t : req.threads)
    if (t < 1 || t > max_threads)
      throw std::invalid_argument(
          fmt::format("bench: --threads {} must be in [1, {}]", t, max_threads));
  if (!req.plot.empty()) check_output_file(req.plot, "--plot");
  std::vector<Accuracy> presets;
  for (const std::string& a : req.accuracies) presets.push_back(parse_accuracy(a));
  const Scenario base = load_scenario(req.scenario);
  std::vector<Dissipation> fluxes;
  for (const std::string& d : req.dissipations) fluxes.push_back(parse_dissipation(d));
  if (fluxes.empty()) fluxes.push_back(base.solver.dissipation);
  const double cache_bytes =
      req.cache_mib > 0 ? req.cache_mib * 1048576.0 : double(sysconf(_SC_LEVEL3_CACHE_SIZE));
  if (!(cache_bytes > 0))
    throw std::invalid_argument("bench: the system does not report its cache; give --cache-mib");
  std::vector<double> fractions = req.fractions;
  std::sort(fractions.begin(), fractions.end());  // peak memory then grows row by row

  fmt::print(
      "{}: fused zone solve, {} timed steps per row (median step after the first), "
      "traffic model with a {:.0f} MiB last-level cache\n\n",
      req.scenario, req.steps - 1, cache_bytes / 1048576.0);
  fmt::print(
      "| grid | points | scheme | flux | threads | time/step (s) | Mupdates/s | B/update (model) | "
      "GB/s (model) | steps to T | zone solve (s, projected) | peak RSS (MiB) | "
      "speed-up vs 1 thread |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  std::map<std::string, ChartSeries> series;
  // Time per step by (grid, scheme, threads) and flux, for the Godunov / Lax-Friedrichs table.
  std::map<std::string, std::map<Dissipation, double>> by_flux;
  for (const Accuracy preset : presets)
    for (double f : fractions)
      for (const Dissipation flux : fluxes) {
        Scenario sc = base;
        sc.axes = scaled_axes(base.axes, f);
        sc.solver.apply(preset);
        sc.solver.dissipation = flux;
        const std::string scheme =
            fmt::format("{} + RK{}", to_string(sc.solver.scheme), sc.solver.rk_order);
        double one_thread = 0;
        for (int t : req.threads) {
          const Row r = run_row(sc, t, req.steps, cache_bytes);
          if (t == 1) one_thread = r.step_seconds;
          fmt::print(
              "| {} | {:.2f} M | {} | {} | {} | {:.3f} | {:.1f} | {:.0f} | {:.2f} | {} | "
              "{:.0f} | {:.0f} | {} |\n",
              shape(sc.axes), r.points / 1e6, scheme, to_string(flux), t, r.step_seconds,
              r.updates_per_second / 1e6, r.bytes, r.bytes * r.updates_per_second / 1e9,
              r.projected_steps, r.projected, r.peak_mib,
              one_thread > 0 && t > 1 ? fmt::format("{:.2f}", one_thread / r.step_seconds) : "-");
          std::fflush(stdout);
          ChartSeries& s = series[fmt::format("{}, {}, {} thread{}", scheme, to_string(flux), t,
                                              t > 1 ? "s" : "")];
          s.x.push_back(double(r.points));
          s.y.push_back(r.step_seconds);
          by_flux[fmt::format("| {} | {} | {} |", shape(sc.axes), scheme, t)][flux] =
              r.step_seconds;
        }
      }
  print_flux_ratios(by_flux);
  if (!req.plot.empty()) {
    LineChart c;
    c.title = fmt::format("{}: time per step of the fused zone solve", req.scenario);
    c.x_label = "grid points";
    c.y_label = "time per step [s]";
    for (auto& [label, s] : series) s.label = label, c.series.push_back(s);
    write_line_chart(req.plot, c);
    fmt::print("\nwrote {}\n", req.plot);
  }
  return 0;
}

}  // namespace hjzones::cli

namespace hjzones::cli {

Command add_bench_command(CLI::App& app) {
  auto req = std::make_shared<BenchRequest>();
  CLI::App* bench = app.add_subcommand(
      "bench", "time the fused zone solve of a scenario on scaled grids (table, scaling plot)");
  bench->add_option("SCENARIO", req->scenario, "scenario file (TOML)")->required();
  bench->add_option("--fractions", req->fractions, "grid sizes as fractions of the scenario's")
      ->delimiter(',');
  bench->add_option("--threads", req->threads, "thread counts, comma separated")->delimiter(',');
  bench->add_option("--accuracy", req->accuracies, "presets, comma separated (low..very_high)")
      ->delimiter(',');
  bench
      ->add_option("--dissipation", req->dissipations,
                   "numerical Hamiltonians, comma separated (godunov|global|local; default: the "
                   "scenario's); godunov with another prints their ratio of time per step")
      ->delimiter(',');
  bench->add_option("--steps", req->steps, "joint steps per row (>= 3; the first not timed)");
  bench->add_option("--cache-mib", req->cache_mib,
                    "last-level cache of the traffic model, MiB (default: the system's)");
  bench->add_option("--plot", req->plot, "scaling plot to write (.png or .svg)");
  return {bench, [req] { return run_bench(*req); }};
}

}  // namespace hjzones::cli
