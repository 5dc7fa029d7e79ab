#include "solve_command.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "examples.hpp"
#include "hjzones/arguments.hpp"
#include "hjzones/boundary.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/progress.hpp"
#include "hjzones/resources.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone_file.hpp"
#include "hjzones/zones.hpp"
#include "plot_command.hpp"

namespace hjzones::cli {
namespace {

template <class Sys>
void override_axes(examples::Example<Sys>& ex, const SolveRequest& req) {
  const std::size_t n = ex.axes.size();
  auto check = [&](std::size_t got, const char* flag) {
    if (got != 0 && got != n)
      throw std::invalid_argument(
          fmt::format("--{}: example '{}' has {} axes, got {} values", flag, req.example, n, got));
  };
  check(req.points.size(), "points");
  check(req.lower.size(), "lower");
  check(req.upper.size(), "upper");
  for (std::size_t k = 0; k < n; ++k) {
    if (!req.points.empty()) ex.axes[k].points = req.points[k];
    if (!req.lower.empty()) ex.axes[k].lower = req.lower[k];
    if (!req.upper.empty()) ex.axes[k].upper = req.upper[k];
  }
  validate_axes(ex.axes, "--points/--lower/--upper");
  if (req.horizon) ex.horizon = *req.horizon;
  if (req.mode) ex.tube = *req.mode == ReachMode::Tube;
}

template <int N>
std::array<double, N> coordinates(const Grid<N>& grid, std::int64_t f) {
  const auto idx = grid.multi_index(f);
  std::array<double, N> x;
  for (int k = 0; k < N; ++k) x[k] = grid.coordinate(k, idx[k]);
  return x;
}

// Prints the step estimate (refused above scheme.step_limit) before the solve starts.
template <class Sys, int N>
void estimate_and_check(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
                        const SolveProblem& problem, const SolveRequest& req) {
  const StepEstimate e = estimate_steps(grid, sys, scheme, problem);
  check_step_limit(scheme, problem, e.dt, req.example);
  if (!req.quiet) fmt::print("{}: about {:.0f} steps (dt {:.4g} s)\n", req.example, e.steps, e.dt);
}

struct SolvedExample {
  std::vector<Axis> axes;
  std::vector<float> values;
  SolveSummary summary;
  SchemeOptions options;
  SolveProblem problem;
};

template <class Sys>
SolvedExample solve_example(examples::Example<Sys> ex, const SolveRequest& req) {
  constexpr int N = Sys::dimension;
  override_axes(ex, req);
  const SchemeOptions& opt = req.options;
  opt.validate();
  SolveProblem problem;
  problem.horizon = ex.horizon;
  problem.mode = ex.tube ? ReachMode::Tube : ReachMode::Set;
  problem.validate();
  // The values and the solver's work arrays, before anything grid-sized is allocated.
  const double arrays = opt.rk_order == 3 ? 3 : 2;
  double points = 1;
  for (const Axis& a : ex.axes) points *= a.points;
  check_fits_in_memory(arrays * sizeof(float) * points,
                       fmt::format("example '{}' on {:.4g} grid points", req.example, points));
  const Grid<N> grid(ex.axes);
  SolveHooks<float> hooks;
  // Before the first line: a Ctrl-C from then on stops the solve at the end of a step.
  hooks.stop_requested = install_interrupt_handler();
  estimate_and_check(grid, ex.system, opt, problem, req);
  std::fflush(stdout);

  std::vector<float> v(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) v[f] = float(ex.target(coordinates(grid, f)));

  ProgressBar bar(req.example, !req.quiet);
  hooks.on_step = [&](const StepInfo& s) { bar.update(s); };
  const SolveSummary sum = solve(grid, ex.system, opt, problem, std::span<float>(v), hooks);
  bar.finish();
  return {ex.axes, std::move(v), sum, opt, problem};
}

SolvedExample solve_by_name(const SolveRequest& req) {
  return examples::with_example(req.example, [&](auto ex) { return solve_example(ex, req); });
}

void print_summary(const std::string& name, const SolvedExample& r) {
  const auto& s = r.summary;
  std::string grid;
  for (const Axis& a : r.axes) grid += (grid.empty() ? "" : " x ") + std::to_string(a.points);
  fmt::print("{}: grid {} ({} points), {} + RK{}, CFL {}, {} LF, {} boundary, {}\n", name, grid,
             point_count(r.axes), to_string(r.options.scheme), r.options.rk_order, r.options.cfl,
             to_string(r.options.dissipation), to_string(r.options.boundary),
             to_string(r.problem.mode));
  fmt::print("  {}\n", s.report());
  fmt::print("  zone (V <= 0): {:.2f} % of the grid; V in [{:.4g}, {:.4g}]\n",
             100 * zone_fraction(r.values), *std::min_element(r.values.begin(), r.values.end()),
             *std::max_element(r.values.begin(), r.values.end()));
  const double array_bytes = double(r.values.size()) * sizeof(float);
  const double peak = double(peak_resident_bytes());
  fmt::print("  peak memory {:.1f} MiB", peak / 1048576.0);
  // As a multiple of one value array once arrays dominate the process's own footprint.
  if (array_bytes >= 16 * 1048576.0)
    fmt::print(" = {:.2f} value arrays of {:.1f} MiB (the solver's work arrays: {})",
               peak / array_bytes, array_bytes / 1048576.0, r.options.rk_order == 3 ? 2 : 1);
  fmt::print("\n");
}

void write(const std::string& path, const std::string& example, const SolvedExample& r) {
  ValueFileContents h;
  h.axes = r.axes;
  h.time = r.summary.final_time;
  // The same dataset and scheme attributes as a zone file.
  h.attributes = zone_file::scheme_attributes(r.options);
  h.attributes.insert({{"example", example},
                       {"mode", std::string(to_string(r.problem.mode))},
                       {"stop_reason", std::string(to_string(r.summary.reason))},
                       {zone_file::program_version_attribute, zone_file::program_version()}});
  write_value_file(path, h, {{zone_file::value_dataset, std::span<const float>(r.values)}});
  fmt::print("  wrote {}\n", path);
}

}  // namespace

int run_solve(const SolveRequest& req) {
  remove_stale_temporary(req.out);
  check_output_file(req.out, "--out");
  const SolvedExample r = solve_by_name(req);
  print_summary(req.example, r);
  if (r.summary.reason != StopReason::ReachedHorizon) {
    fmt::print(stderr, "hjzones: solve stopped early ({}); {} not written\n",
               to_string(r.summary.reason), req.out);
    const int sig = interrupt_signal();
    return r.summary.reason == StopReason::Interrupted ? 128 + (sig ? sig : SIGINT) : 1;
  }
  write(req.out, req.example, r);
  return 0;
}

int run_demo(const std::string& out_dir, int threads, bool quiet) {
  std::filesystem::create_directories(out_dir);
  for (const char* f : {"air3d.h5", "air3d_psi_pi.png"})
    check_output_file((std::filesystem::path(out_dir) / f).string(), "--out-dir");
  SolveRequest req;
  req.quiet = quiet;
  req.options.threads = threads;
  req.options.apply(Accuracy::Medium);

  // Single integrator: the tube of a disc is the disc grown by speed * s (analytic).
  req.example = "single_integrator";
  const SolvedExample si = solve_by_name(req);
  print_summary(req.example, si);
  const Grid<2> g2(si.axes);
  double err = 0;
  for (std::int64_t f = 0; f < g2.size(); ++f) {
    const auto x = coordinates(g2, f);
    const double exact = std::hypot(x[0], x[1]) - 0.5 - si.summary.final_time;
    if (std::abs(exact) < 0.3) err = std::max(err, std::abs(si.values[f] - exact));
  }
  fmt::print("  max |V - (|x| - 0.5 - s)| within 0.3 of the front: {:.4f} (grid spacing {:.4f})\n",
             err, g2.spacing(0));

  req.example = "air3d";
  const SolvedExample air = solve_by_name(req);
  print_summary(req.example, air);
  if (air.summary.reason != StopReason::ReachedHorizon) return 130;
  const std::string file = (std::filesystem::path(out_dir) / "air3d.h5").string();
  write(file, "air3d", air);
  // The classic picture: the capture set for a pursuer heading towards the evader.
  return run_plot({file,
                   {"x", "y"},
                   {"psi=3.14159265"},
                   (std::filesystem::path(out_dir) / "air3d_psi_pi.png").string()});
}

}  // namespace hjzones::cli

namespace hjzones::cli {
namespace {

// The examples' grid flags, parsed by the library's strict list parsers.
struct AxisFlags {
  std::string points, lower, upper;
  void apply(SolveRequest& req) const {
    if (!points.empty())
      for (long long n : parse_integer_list(points, "--points", 3, std::numeric_limits<int>::max()))
        req.points.push_back(int(n));
    if (!lower.empty()) req.lower = parse_number_list(lower, "--lower");
    if (!upper.empty()) req.upper = parse_number_list(upper, "--upper");
  }
};

// What the solve command's flags hold before they become a SolveRequest.
struct SolveFlags {
  SolveRequest req;
  AxisFlags axes;
  std::string scheme, accuracy, mode, dissipation = "global", boundary = "extrapolate";
  std::optional<int> rk;
  std::optional<double> cfl, horizon, step_limit;
};

}  // namespace

Command add_solve_command(CLI::App& app) {
  auto f = std::make_shared<SolveFlags>();
  CLI::App* solve = app.add_subcommand("solve", "solve a shipped example and write its value");
  solve->add_option("EXAMPLE", f->req.example, examples::names())->required();
  solve->add_option("--points", f->axes.points, "points per axis, comma separated");
  solve->add_option("--lower", f->axes.lower, "lower bound per axis, comma separated");
  solve->add_option("--upper", f->axes.upper,
                    "upper bound per axis, comma separated (periodic: end of period)");
  solve->add_option("--horizon", f->horizon, "final time-to-go T [s]")
      ->check(number_check("--horizon", 0, true));
  solve->add_option("--accuracy", f->accuracy,
                    "preset: low (upwind1+RK1) | medium (eno2+RK2, default) | high (weno5+RK3) "
                    "| very_high (weno5+RK3, CFL 0.5)");
  solve->add_option("--scheme", f->scheme,
                    fmt::format("{} (overrides --accuracy)", scheme_names()));
  solve->add_option("--rk", f->rk, "Runge-Kutta order 1|2|3 (overrides --accuracy)");
  solve->add_option("--cfl", f->cfl, "CFL number in (0, 1] (default 0.75)")
      ->check(number_check("--cfl", 0, true));
  solve
      ->add_option("--step-limit", f->step_limit,
                   "refuse a solve needing more steps than this (default 100000)")
      ->check(number_check("--step-limit", 1, false));
  solve->add_option("--dissipation", f->dissipation,
                    std::string(dissipation_names) + ": Lax-Friedrichs or per-axis Godunov");
  solve->add_option("--boundary", f->boundary,
                    std::string(boundary_names) +
                        ": ghost values beyond a non-periodic face (default extrapolate)");
  solve->add_option("--mode", f->mode, "set|tube (default: the example's)");
  solve->add_option("--threads", f->req.options.threads, "OpenMP threads (0: all)")
      ->check(threads_check());
  solve->add_flag("--quiet", f->req.quiet, "no progress bar");
  solve->add_option("--out", f->req.out, "value file to write (HDF5)")->required();
  return {solve, [f] {
            SolveRequest& req = f->req;
            f->axes.apply(req);
            if (f->step_limit) req.options.step_limit = *f->step_limit;
            req.options.apply(f->accuracy.empty() ? Accuracy::Medium : parse_accuracy(f->accuracy));
            if (!f->scheme.empty()) req.options.scheme = parse_scheme(f->scheme);
            if (f->rk) req.options.rk_order = *f->rk;
            if (f->cfl) req.options.cfl = *f->cfl;
            req.options.dissipation = parse_dissipation(f->dissipation);
            req.options.boundary = parse_boundary(f->boundary);
            if (!f->mode.empty()) req.mode = parse_mode(f->mode);
            req.horizon = f->horizon;
            return run_solve(req);
          }};
}

Command add_solver_demo_command(CLI::App& app) {
  auto f = std::make_shared<DemoFlags>();
  CLI::App* demo =
      app.add_subcommand("solver-demo", "the solver demo: single integrator and air3D");
  add_demo_flags(demo, *f);
  return {demo, [f] { return run_demo(f->out_dir, f->threads, f->quiet); }};
}

}  // namespace hjzones::cli
