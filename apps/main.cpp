// hjzones command line: solve shipped examples, run the demo.
#include <fcntl.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench_command.hpp"
#include "examples.hpp"
#include "hjzones/arguments.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/solver_options.hpp"
#include "plot_command.hpp"
#include "scene_command.hpp"
#include "solve_command.hpp"
#include "verify_command.hpp"
#include "zone_commands.hpp"

namespace {

using namespace hjzones;

// CLI11's own range checks print DBL_MAX in full; these name the bound in words, through the
// library's strict parsers. CLI11 names the option in front of these messages.
// `accepts(text)` is false (or throws) for a value the option refuses; `must_be` says why.
template <class Accepts>
CLI::Validator strict_check(Accepts accepts, const std::string& must_be,
                            const std::string& description) {
  return CLI::Validator(
      [=](std::string& text) {
        try {
          if (accepts(text)) return std::string();
        } catch (const std::exception&) {
        }
        return fmt::format("'{}' must be {}", text, must_be);
      },
      description);
}
CLI::Validator integer_check(const char* what, long long lo, long long hi) {
  return strict_check(
      [=](const std::string& t) {
        parse_integer(t, what, lo, hi);
        return true;
      },
      fmt::format("an integer in [{}, {}]", lo, hi), fmt::format("{}..{}", lo, hi));
}
CLI::Validator threads_check() {
  return strict_check(
      [](const std::string& t) {
        parse_integer(t, "--threads", 0, max_threads);
        return true;
      },
      fmt::format("an integer in [0, {}] (0: all cores)", max_threads),
      fmt::format("0..{}", max_threads));
}
CLI::Validator number_check(const char* what, double lo, bool open_lo) {
  const std::string bound = fmt::format("{} {}", open_lo ? ">" : ">=", lo);
  return strict_check(
      [=](const std::string& t) {
        const double v = parse_finite_number(t, what);
        return open_lo ? v > lo : v >= lo;
      },
      "a finite number " + bound, bound);
}
CLI::Validator finite_check(const char* what) {
  return strict_check(
      [=](const std::string& t) {
        parse_finite_number(t, what);
        return true;
      },
      "a finite number", "finite");
}

// The examples' grid flags, parsed by the library's strict list parsers.
struct AxisFlags {
  std::string points, lower, upper;
  void apply(cli::SolveRequest& req) const {
    if (!points.empty())
      for (long long n : parse_integer_list(points, "--points", 3, std::numeric_limits<int>::max()))
        req.points.push_back(int(n));
    if (!lower.empty()) req.lower = parse_number_list(lower, "--lower");
    if (!upper.empty()) req.upper = parse_number_list(upper, "--upper");
  }
};

// The flags verify and falsify share.
void check_flags(CLI::App* app, std::string& zone, std::string& dataset, bool& buffer, int& threads,
                 std::string& plot, bool& quiet) {
  app->add_option("ZONE", zone, "zone file (HDF5)")->required();
  app->add_option("--dataset", dataset, "zone (default) | baseline");
  app->add_flag("--with-buffer", buffer, "collide at collision_radius + safety_buffer");
  app->add_option("--threads", threads, "threads (0: all)")->check(threads_check());
  app->add_option("--plot", plot, "folder for pictures (PNG and SVG)");
  app->add_flag("--quiet", quiet, "no progress");
}

// A first argument that is neither a flag nor a subcommand, named (CLI11 would only say that
// a subcommand is required).
void check_subcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == argv[1]) return;
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  throw std::invalid_argument(
      fmt::format("unknown subcommand '{}' (subcommands: {})", argv[1], names));
}

// A closed standard stream's descriptor would go to the next file opened, and printing would
// write into that file: each closed one is opened on /dev/null. Returns whether standard output
// was open.
bool open_standard_streams() {
  bool stdout_open = true;
  for (int fd = 0; fd <= 2; ++fd)
    if (fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
      if (fd == 1) stdout_open = false;
      if (open("/dev/null", O_RDWR) < 0) break;  // takes fd, the lowest free descriptor
    }
  return stdout_open;
}

}  // namespace

int main(int argc, char** argv) {
  if (!open_standard_streams()) {
    fmt::print(stderr,
               "hjzones: error: standard output is closed; give it a file (>/dev/null to "
               "discard what hjzones prints)\n");
    return 2;
  }
  CLI::App app{"hjzones: Hamilton-Jacobi reachability for perception safety zones"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hjzones " HJZONES_VERSION);

  cli::SolveRequest req;
  AxisFlags axis_flags;
  std::string scheme, accuracy, mode, dissipation = "global", boundary = "extrapolate";
  std::optional<int> rk;
  std::optional<double> cfl, horizon, step_limit;
  CLI::App* solve = app.add_subcommand("solve", "solve a shipped example and write its value");
  solve->add_option("EXAMPLE", req.example, examples::names())->required();
  solve->add_option("--points", axis_flags.points, "points per axis, comma separated");
  solve->add_option("--lower", axis_flags.lower, "lower bound per axis, comma separated");
  solve->add_option("--upper", axis_flags.upper,
                    "upper bound per axis, comma separated (periodic: end of period)");
  solve->add_option("--horizon", horizon, "final time-to-go T [s]")
      ->check(number_check("--horizon", 0, true));
  solve->add_option("--accuracy", accuracy,
                    "preset: low (upwind1+RK1) | medium (eno2+RK2, default) | high (weno5+RK3) "
                    "| very_high (weno5+RK3, CFL 0.5)");
  solve->add_option("--scheme", scheme, fmt::format("{} (overrides --accuracy)", scheme_names()));
  solve->add_option("--rk", rk, "Runge-Kutta order 1|2|3 (overrides --accuracy)");
  solve->add_option("--cfl", cfl, "CFL number in (0, 1] (default 0.75)")
      ->check(number_check("--cfl", 0, true));
  solve
      ->add_option("--step-limit", step_limit,
                   "refuse a solve needing more steps than this (default 100000)")
      ->check(number_check("--step-limit", 1, false));
  solve->add_option("--dissipation", dissipation,
                    std::string(dissipation_names) + ": Lax-Friedrichs or per-axis Godunov");
  solve->add_option("--boundary", boundary,
                    std::string(boundary_names) +
                        ": ghost values beyond a non-periodic face (default extrapolate)");
  solve->add_option("--mode", mode, "set|tube (default: the example's)");
  solve->add_option("--threads", req.options.threads, "OpenMP threads (0: all)")
      ->check(threads_check());
  solve->add_flag("--quiet", req.quiet, "no progress bar");
  solve->add_option("--out", req.out, "value file to write (HDF5)")->required();

  cli::ComputeRequest comp;
  comp.job.out_argument = "--out";
  std::string method = "fused";
  CLI::App* compute = app.add_subcommand("compute", "compute a maneuver zone from a scenario");
  compute->add_option("SCENARIO", comp.job.scenario, "scenario file (TOML)")->required();
  compute->add_option("--method", method, "fused (one solve, default) | sweep (K solves)");
  compute
      ->add_option("--collision-times", comp.job.collision_times,
                   "K of --method sweep (default: the scenario's sweep_collision_times)")
      ->check(CLI::Range(1, max_sweep_collision_times));
  compute->add_flag("--baseline", comp.job.baseline, "also compute the zone without the maneuver");
  compute->add_option("--accuracy", comp.job.accuracy,
                      "preset replacing the scenario's solver.accuracy: low | medium | high | "
                      "very_high");
  compute->add_option("--threads", comp.job.threads, "OpenMP threads (0: all; default: scenario's)")
      ->check(threads_check());
  compute
      ->add_option("--step-limit", comp.job.step_limit,
                   "refuse a solve needing more steps than this (default: the scenario's "
                   "solver.step_limit, 100000)")
      ->check(number_check("--step-limit", 1, false));
  compute->add_flag("--quiet", comp.quiet, "no progress bar");
  compute
      ->add_option("--checkpoint-every", comp.job.checkpoint_every,
                   "seconds between checkpoints to OUT.checkpoint (default 300; 0: only on "
                   "Ctrl-C)")
      ->check(number_check("--checkpoint-every", 0, false));
  compute->add_flag("--resume", comp.job.resume, "continue from OUT.checkpoint");
  compute->add_option("--out", comp.job.out, "zone file to write (HDF5)")->required();

  std::vector<std::string> volume_files;
  CLI::App* volume = app.add_subcommand("volume", "zone and baseline volumes and their ratio");
  volume->add_option("ZONE", volume_files, "zone files (HDF5)")->required();

  cli::QueryRequest q;
  CLI::App* query = app.add_subcommand(
      "query", "the zone's value and verdict (inside, outside, off_grid) at the states of a CSV");
  query->add_option("ZONE", q.zone, "zone file (HDF5)")->required();
  query->add_option("STATES", q.states, "CSV file, a header naming the zone's axes")->required();
  query->add_option("--out", q.out, "CSV file to write (default -: standard output)");
  query->add_option("--dataset", q.dataset, "zone (default) | baseline | both");
  query->add_option("--margin", q.margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  query->add_option("--threads", q.threads, "threads (0: all)")->check(threads_check());

  cli::ExportRequest ex;
  CLI::App* exp = app.add_subcommand(
      "export", "a compact zone file: values as 8- or 16-bit codes, rounded towards the inside");
  exp->add_option("ZONE", ex.zone, "zone file (HDF5)")->required();
  exp->add_option("--out", ex.out, "the compact zone file")->required();
  exp->add_option("--bits", ex.bits, "8 or 16 (default 16)");
  exp->add_option("--scale", ex.scale,
                  "m: codes evenly spaced in asinh(V / scale), finest near 0 (default 1)")
      ->check(number_check("--scale", 0, true));
  exp->add_option("--max-growth", ex.max_growth,
                  "fail if the compact zone holds more nodes than the float one by more than "
                  "this share (default 0.01)")
      ->check(number_check("--max-growth", 0, false));

  cli::SceneRequest sc;
  CLI::App* scene = app.add_subcommand(
      "scene", "the zone's verdict on every object at every step of a CommonRoad scenario");
  scene->add_option("ZONE", sc.zone, "zone file (HDF5)")->required();
  scene->add_option("SCENARIO", sc.scenario, "CommonRoad scenario (XML, 2020a)")->required();
  scene->add_option("--out", sc.out, "CSV table to write (default -: standard output)");
  scene
      ->add_option("--ego", sc.ego,
                   "the ego's obstacle id (default: the planning problem's vehicle)")
      ->check(integer_check("--ego", 1, std::numeric_limits<long>::max()));
  scene->add_option("--margin", sc.margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  scene->add_option("--draw", sc.draw, "steps to draw, comma separated")->delimiter(',');
  scene->add_option("--draw-dir", sc.draw_dir, "folder for the pictures (default .)");
  scene->add_option("--format", sc.format, "png (default) | svg");
  scene->add_option("--view", sc.view,
                    "pictures: half-width of the view around the ego, m (default: the zone's box)");
  scene->add_option("--threads", sc.threads, "threads (0: all)")->check(threads_check());

  cli::FramesRequest fr;
  CLI::App* frames = app.add_subcommand(
      "frames", "perception frames (JSON Lines) from a CommonRoad scenario, simulated detector");
  frames->add_option("--from", fr.scenario, "CommonRoad scenario (XML, 2020a)")->required();
  frames->add_option("--out", fr.out, "frames file to write (JSON Lines)")->required();
  frames->add_option("--ego", fr.ego, "the ego's obstacle id (default: the planning problem's)")
      ->check(integer_check("--ego", 1, std::numeric_limits<long>::max()));
  frames->add_option("--miss-rate", fr.detector.miss_rate,
                     "miss probability at distance 0 (default 0.05), rising to 1 at --range");
  frames->add_option("--range", fr.detector.range, "detection range, m (default 100)");
  frames->add_option("--detector-noise", fr.detector.position_noise,
                     "position noise (standard deviation), m (default 0.3)");
  frames->add_option("--heading-noise", fr.detector.heading_noise,
                     "heading noise, rad (default 0.05)");
  frames->add_option("--speed-noise", fr.detector.speed_noise, "speed noise, m/s (default 0.3)");
  frames->add_option("--false-alarms", fr.detector.false_alarms,
                     "mean false alarms per frame (default 0.5)");
  frames->add_option("--seed", fr.detector.seed, "random seed (default 1)");

  cli::FilterRequest fi;
  CLI::App* filter = app.add_subcommand(
      "filter",
      "detection recall and precision over all objects, the zone's, the baseline's "
      "and a radius");
  filter->add_option("ZONE", fi.zone, "zone file (HDF5)")->required();
  filter->add_option("FRAMES", fi.frames, "frames file (JSON Lines, hjzones frames)")->required();
  filter
      ->add_option("--match-radius", fi.options.match_radius,
                   "a detection matches an object within this, m (default 2)")
      ->check(number_check("--match-radius", 0, true));
  filter->add_option("--radius", fi.options.radius, "the plain distance subset, m (default 50)")
      ->check(number_check("--radius", 0, true));
  filter->add_option("--margin", fi.options.margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  filter->add_option("--threads", fi.options.threads, "threads (0: all)")->check(threads_check());

  std::string demo_out = "out", demo_scenarios = "scenarios";
  int demo_threads = 0;
  bool demo_quiet = false;
  CLI::App* demo = app.add_subcommand(
      "demo", "the main job: demo lane-change, turn and emergency-stop zones, table, pictures");
  demo->add_option("--scenarios", demo_scenarios, "folder with the *_demo.toml scenarios");
  CLI::App* solver_demo =
      app.add_subcommand("solver-demo", "the solver demo: single integrator and air3D");
  for (CLI::App* d : {demo, solver_demo}) {
    d->add_option("--out-dir", demo_out, "folder for the files written");
    d->add_option("--threads", demo_threads, "OpenMP threads (0: all)")->check(threads_check());
    d->add_flag("--quiet", demo_quiet, "no progress bar");
  }

  cli::PlotRequest plot_req;
  CLI::App* plot = app.add_subcommand("plot", "draw a 2D slice of a value or zone file (PNG/SVG)");
  plot->add_option("FILE", plot_req.file, "value file (HDF5)")->required();
  plot->add_option("--axes", plot_req.axes, "the two axes to draw: NAME,NAME")
      ->delimiter(',')
      ->required();
  plot->add_option("--at", plot_req.at, "the other axes' values: NAME=VALUE,...")->delimiter(',');
  plot->add_option("--out", plot_req.out, "picture to write (.png or .svg)")->required();

  cli::BenchRequest bench_req;
  CLI::App* bench = app.add_subcommand(
      "bench", "time the fused zone solve of a scenario on scaled grids (table, scaling plot)");
  bench->add_option("SCENARIO", bench_req.scenario, "scenario file (TOML)")->required();
  bench->add_option("--fractions", bench_req.fractions, "grid sizes as fractions of the scenario's")
      ->delimiter(',');
  bench->add_option("--threads", bench_req.threads, "thread counts, comma separated")
      ->delimiter(',');
  bench->add_option("--accuracy", bench_req.accuracies, "presets, comma separated (low..very_high)")
      ->delimiter(',');
  bench
      ->add_option("--dissipation", bench_req.dissipations,
                   "numerical Hamiltonians, comma separated (godunov|global|local; default: the "
                   "scenario's); godunov with another prints their ratio of time per step")
      ->delimiter(',');
  bench->add_option("--steps", bench_req.steps, "joint steps per row (>= 3; the first not timed)");
  bench->add_option("--cache-mib", bench_req.cache_mib,
                    "last-level cache of the traffic model, MiB (default: the system's)");
  bench->add_option("--plot", bench_req.plot, "scaling plot to write (.png or .svg)");

  cli::VerifyRequest ver;
  CLI::App* verify = app.add_subcommand(
      "verify", "the paper's completeness protocol on a zone file (Table I: TP/TN/FP/FN)");
  check_flags(verify, ver.zone, ver.dataset, ver.options.safety_buffer, ver.options.threads,
              ver.plot_dir, ver.quiet);
  verify->add_option("--trials", ver.options.trials, "initial states (default 22944)")
      ->check(CLI::Range(1, 100000000));
  verify->add_option("--headings", ver.options.headings, "contender headings swept (default 8)")
      ->check(CLI::Range(1, 1000));
  verify->add_option("--ego-speeds", ver.options.ego_speeds, "ego speeds swept (default 4)")
      ->check(CLI::Range(1, 1000));
  verify
      ->add_option("--contender-speeds", ver.options.contender_speeds,
                   "contender speeds swept (default 3)")
      ->check(CLI::Range(1, 1000));
  verify
      ->add_option("--profiles", ver.options.profiles,
                   "the ego's reference profiles (a_E, or the stop's deceleration), comma "
                   "separated (default: the maneuver's)")
      ->delimiter(',');
  verify->add_option("--seed", ver.options.seed, "the lattice's random shift (default 1)");
  verify->add_option("--csv", ver.csv, "every trial to this CSV file");
  verify->add_flag("--resume", ver.resume,
                   "keep the trials of the --csv file of an interrupted run and do the rest");

  cli::CalibrateRequest cal;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "the smallest value margin with no miss in verify and falsify, confirmed on "
      "other trials; writes the zone file with the margin applied");
  calibrate->add_option("ZONE", cal.zone, "zone file (HDF5)")->required();
  calibrate->add_option("--out", cal.out, "the calibrated zone file")->required();
  calibrate->add_option("--trials", cal.options.verify.trials, "protocol trials (default 22944)")
      ->check(CLI::Range(1, 100000000));
  calibrate->add_option("--states", cal.options.falsify.states, "searched states (default 2000)")
      ->check(CLI::Range(1, 100000000));
  calibrate->add_option("--fit-seed", cal.options.fit_seed, "seed of the fitting set (default 1)");
  calibrate->add_option("--confirm-seed", cal.options.confirm_seed,
                        "seed of the confirming set (default 2)");
  calibrate->add_option("--step", cal.options.step, "margin increments, m (default 0.05)");
  calibrate->add_option("--max-rounds", cal.options.max_rounds, "rounds (default 12)");
  calibrate->add_option("--max-margin", cal.options.max_margin, "largest margin, m (default 20)");
  std::string cal_dataset = "zone";
  calibrate
      ->add_option("--dataset", cal_dataset,
                   "the set calibrated: zone (default) or baseline (its own margin)")
      ->check(CLI::IsMember({"zone", "baseline"}));
  int cal_threads = 0;
  calibrate->add_option("--threads", cal_threads, "threads (0: all)")->check(threads_check());
  calibrate->add_flag("--resume", cal.resume,
                      "keep the finished rounds of an interrupted run (OUT.rounds.csv)");
  calibrate->add_flag("--quiet", cal.quiet, "no progress");

  cli::FalsifyRequest fal;
  CLI::App* falsify = app.add_subcommand(
      "falsify", "search both vehicles' inputs for collisions from states outside a zone");
  check_flags(falsify, fal.zone, fal.dataset, fal.options.safety_buffer, fal.options.threads,
              fal.plot_dir, fal.quiet);
  falsify->add_option("--states", fal.options.states, "states searched (default 2000)")
      ->check(CLI::Range(1, 100000000));
  falsify->add_option("--band", fal.options.band, "near the boundary: 0 < V <= band (default 3)")
      ->check(number_check("--band", 0, true));
  falsify
      ->add_option("--random-share", fal.options.random_share,
                   "share of states drawn anywhere outside (default 0.2)")
      ->check(CLI::Range(0.0, 1.0));
  falsify->add_flag("--at-start", fal.options.at_start,
                    "states at the maneuver's start (psi_E = 0, y_E = 0)");
  falsify->add_option("--pieces", fal.options.pieces, "constant input pieces (default 4)")
      ->check(CLI::Range(1, 16));
  falsify
      ->add_option("--evaluations", fal.options.evaluations, "simulations per state (default 2000)")
      ->check(CLI::Range(100, 100000000));
  falsify->add_option("--seed", fal.options.seed, "the states' random seed (default 1)");
  falsify->add_option("--csv", fal.csv, "every searched state to this CSV file");
  falsify->add_option("--counterexamples", fal.counterexamples,
                      "the counterexamples and their inputs to this CSV file");
  falsify->add_option("--paths", fal.paths, "the counterexamples' world paths to this CSV file");
  falsify->add_option("--plot-count", fal.plot_count, "counterexamples drawn (default 12)")
      ->check(CLI::Range(0, 100000));

  try {
    check_subcommand(app, argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjzones: error: {}\n", e.what());
    return 2;
  }
  auto run = [&]() -> int {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {  // CLI11_PARSE, but the output checked below
      return app.exit(e);
    }
    if (solve->parsed()) {
      axis_flags.apply(req);
      if (step_limit) req.options.step_limit = *step_limit;
      req.options.apply(accuracy.empty() ? Accuracy::Medium : parse_accuracy(accuracy));
      if (!scheme.empty()) req.options.scheme = parse_scheme(scheme);
      if (rk) req.options.rk_order = *rk;
      if (cfl) req.options.cfl = *cfl;
      req.options.dissipation = parse_dissipation(dissipation);
      req.options.boundary = parse_boundary(boundary);
      if (!mode.empty()) req.mode = parse_mode(mode);
      req.horizon = horizon;
      return cli::run_solve(req);
    }
    if (plot->parsed()) return cli::run_plot(plot_req);
    if (bench->parsed()) return cli::run_bench(bench_req);
    if (compute->parsed()) {
      comp.job.method = parse_method(method);
      return cli::run_compute(comp);
    }
    if (volume->parsed()) return cli::run_volume(volume_files);
    if (query->parsed()) return cli::run_query(q);
    if (exp->parsed()) return cli::run_export(ex);
    if (scene->parsed()) return cli::run_scene(sc);
    if (frames->parsed()) return cli::run_frames(fr);
    if (filter->parsed()) return cli::run_filter(fi);
    if (verify->parsed()) return cli::run_verify(ver);
    if (falsify->parsed()) return cli::run_falsify(fal);
    if (calibrate->parsed()) {
      cal.options.verify.threads = cal.options.falsify.threads = cal_threads;
      cal.options.dataset = parse_zone_dataset(cal_dataset);
      return cli::run_calibrate(cal);
    }
    if (solver_demo->parsed()) return cli::run_demo(demo_out, demo_threads, demo_quiet);
    return cli::run_zone_demo(demo_scenarios, demo_out, demo_threads, demo_quiet);
  };
  int rc = 0;
  try {
    rc = run();
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjzones: error: {}\n", e.what());
    rc = 2;
  }
  // What was printed must have reached standard output (a full disk, a closed pipe): a command
  // whose output was lost does not succeed.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    fmt::print(stderr, "hjzones: error: writing to standard output failed: {}\n",
               std::strerror(errno));
    return rc ? rc : 2;
  }
  return rc;
}
