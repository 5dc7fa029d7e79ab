#include "verify_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hjzones/output_file.hpp"
#include "hjzones/plot.hpp"
#include "hjzones/progress.hpp"
#include "hjzones/verification_jobs.hpp"
#include "hjzones/zone.hpp"
#include "zone_commands.hpp"

namespace hjzones::cli {
namespace {

// "verify: 1234/22944" on stderr when it is a terminal, at most 5 times a second.
std::function<void(std::int64_t, std::int64_t)> progress_printer(const char* what, bool quiet) {
  const bool tty = !quiet && isatty(fileno(stderr));
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return [=](std::int64_t done, std::int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (tty && (now - *last > std::chrono::milliseconds(200) || done == total)) {
      *last = now;
      fmt::print(stderr, "\r{}: {}/{}{}", what, done, total, done == total ? "\n" : "");
    }
  };
}

using Rgb = std::array<double, 3>;
constexpr Rgb class_colour[] = {
    {0.10, 0.60, 0.20}, {0.62, 0.62, 0.62}, {0.95, 0.60, 0.10}, {0.85, 0.05, 0.05}};
constexpr Rgb ego_colour{0.05, 0.20, 0.70}, contender_colour{0.80, 0.10, 0.10};

// The zone (and baseline) slice through the plane axes at `state`.
SlicePlot slice_at(const Zone& f, ZoneDataset dataset, const std::array<int, 2>& plane,
                   const std::vector<double>& state) {
  SlicePlot p;
  const bool base = dataset == ZoneDataset::Baseline;
  p.zone = f.slice(plane[0], plane[1], state, dataset);
  p.zone_label = base ? "baseline (V <= 0)" : "zone (V <= 0)";
  if (!base && f.has_baseline())
    p.baseline = f.slice(plane[0], plane[1], state, ZoneDataset::Baseline);
  return p;
}

void add_path(SlicePlot& p, const std::vector<Pose>& poses, Rgb rgb, std::string label) {
  PlotLayer l;
  for (const Pose& q : poses) l.x.push_back(q.x), l.y.push_back(q.y);
  l.rgb = rgb;
  l.label = std::move(label);
  p.layers.push_back(std::move(l));
}

// The run moved so that the contender starts at its state's plane coordinates: the slice's
// coordinates (relative for the turn, lane-frame for the lane change) then hold both paths.
WorldRun in_plane(WorldRun run, const std::vector<double>& state, const std::array<int, 2>& plane) {
  const double dx = state[std::size_t(plane[0])] - run.contender.front().x;
  const double dy = state[std::size_t(plane[1])] - run.contender.front().y;
  for (auto* path : {&run.ego, &run.contender})
    for (Pose& q : *path) q.x += dx, q.y += dy;
  return run;
}

void write_both(const std::string& stem, const SlicePlot& p) {
  write_slice_plot(stem + ".png", p);
  write_slice_plot(stem + ".svg", p);
}

// Fig. 3 of the paper: per slice (contender heading and both speeds) with the most false
// negatives (then true positives), the zone, the trials' initial states by class, the ego's
// path and the contender's paths of the false negatives (or of some true positives).
void plot_verification(const std::string& dir, const Zone& f, const VerifyOptions& o,
                       const VerifyResult& r) {
  const std::array<int, 2> plane = position_axes(f.scenario().maneuver);
  std::map<std::vector<double>, std::vector<std::size_t>> slices;
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    std::vector<double> key = r.trials[i].state;
    key[std::size_t(plane[0])] = key[std::size_t(plane[1])] = 0;
    slices[key].push_back(i);
  }
  std::vector<std::pair<std::pair<int, int>, const std::vector<std::size_t>*>> ranked;
  for (const auto& [key, idx] : slices) {
    int fn = 0, tp = 0;
    for (std::size_t i : idx) {
      fn += r.trials[i].classify() == TrialClass::FalseNegative;
      tp += r.trials[i].classify() == TrialClass::TruePositive;
    }
    ranked.push_back({{fn, tp}, &idx});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t s = 0; s < std::min<std::size_t>(6, ranked.size()); ++s) {
    const std::vector<std::size_t>& idx = *ranked[s].second;
    const Trial& first = r.trials[idx[0]];
    SlicePlot p = slice_at(f, o.dataset, plane, first.state);
    std::string where;
    for (std::size_t k = 0; k < r.axis_names.size(); ++k)
      if (int(k) != plane[0] && int(k) != plane[1])
        where += fmt::format("{}{} = {:.3g}", where.empty() ? "" : ", ", r.axis_names[k],
                             first.state[k]);
    p.title = fmt::format("{} trials at {}", idx.size(), where);
    int paths = 0;
    std::vector<Pose> ego_path;  // the longest of the runs drawn: the others stop earlier
    const bool has_fn = ranked[s].first.first > 0;
    for (std::size_t i : idx) {
      const Trial& t = r.trials[i];
      const bool wanted = has_fn ? t.classify() == TrialClass::FalseNegative
                                 : t.classify() == TrialClass::TruePositive;
      if (!wanted || paths >= (has_fn ? 12 : 5)) continue;
      const WorldRun run =
          in_plane(verify_run(f, o, t.state, std::max(0, t.profile), t.steering), t.state, plane);
      if (run.ego.size() > ego_path.size()) ego_path = run.ego;
      add_path(p, run.contender, contender_colour,
               paths == 0 ? fmt::format("contender ({})", to_string(t.classify())) : "");
      ++paths;
    }
    if (!ego_path.empty()) add_path(p, ego_path, ego_colour, "ego path (longest run)");
    for (int c = 0; c < 4; ++c) {
      PlotLayer l;
      l.kind = PlotLayer::Kind::Points;
      l.rgb = class_colour[c];
      l.size = c == int(TrialClass::FalseNegative) ? 3.5 : 2.0;
      for (std::size_t i : idx)
        if (int(r.trials[i].classify()) == c) {
          l.x.push_back(r.trials[i].state[std::size_t(plane[0])]);
          l.y.push_back(r.trials[i].state[std::size_t(plane[1])]);
        }
      l.label = fmt::format("{} ({})", to_string(TrialClass(c)), l.x.size());
      p.layers.push_back(std::move(l));
    }
    write_both(fmt::format("{}/slice_{}", dir, s + 1), p);
  }
}

// One picture per counterexample (largest zone values first, those the box explains last):
// the zone slice at its state, both paths, the starts and the positions at the collision.
void plot_counterexamples(const std::string& dir, const Zone& f, const FalsifyOptions& o,
                          int plot_count, const FalsifyResult& r) {
  const std::array<int, 2> plane = position_axes(f.scenario().maneuver);
  std::vector<const Counterexample*> order;
  for (const Counterexample& c : r.counterexamples) order.push_back(&c);
  // Those the box explains (leaving it) after the others.
  auto boxed = [](const Counterexample* c) { return c->leaves_box(); };
  std::stable_sort(order.begin(), order.end(), [&](const auto* a, const auto* b) {
    return boxed(a) != boxed(b) ? !boxed(a) : a->zone_value > b->zone_value;
  });
  for (std::size_t n = 0; n < std::min<std::size_t>(std::size_t(plot_count), order.size()); ++n) {
    Counterexample c = *order[n];
    c.run = in_plane(std::move(c.run), c.state, plane);
    SlicePlot p = slice_at(f, o.dataset, plane, c.state);
    const double t_hit = o.dataset == ZoneDataset::Zone ? c.value.hit_time : c.value.contact_time;
    p.title = fmt::format("state {}: V = {:.2f}, collision at t = {:.2f} s", c.index, c.zone_value,
                          t_hit);
    add_path(p, c.run.ego, ego_colour, "ego path");
    add_path(p, c.run.contender, contender_colour, "contender path");
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto* path : {&c.run.ego, &c.run.contender})
      for (const Pose& q : *path)
        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y),
        y1 = std::max(y1, q.y);
    const double pad = 0.1 * std::max(x1 - x0, y1 - y0) + 3;
    p.window = std::array<double, 4>{x0 - pad, x1 + pad, y0 - pad, y1 + pad};
    const std::size_t k =
        std::min(c.run.ego.size() - 1, std::size_t(std::lround(t_hit / c.run.step)));
    PlotLayer start, hit;
    start.kind = hit.kind = PlotLayer::Kind::Points;
    start.size = 4, hit.size = 5;
    start.rgb = {0.3, 0.3, 0.3};
    start.label = "starts";
    hit.label = "at the collision";
    for (const auto* path : {&c.run.ego, &c.run.contender}) {
      start.x.push_back(path->front().x), start.y.push_back(path->front().y);
      hit.x.push_back((*path)[k].x), hit.y.push_back((*path)[k].y);
    }
    p.layers.push_back(std::move(start));
    p.layers.push_back(std::move(hit));
    write_both(fmt::format("{}/counterexample_{}", dir, n + 1), p);
  }
}

}  // namespace

// The job's report lines on standard output, its warnings on standard error, its progress as
// progress_printer's, and Ctrl-C or SIGTERM as its stop.
VerificationJobEvents job_events(const char* what, bool quiet) {
  VerificationJobEvents e;
  e.message = [](const std::string& line) {
    fmt::print("{}\n", line);
    std::fflush(stdout);
  };
  e.warning = [](const std::string& line) { fmt::print(stderr, "hjzones: {}\n", line); };
  e.progress = progress_printer(what, quiet);
  e.stop_requested = install_interrupt_handler();
  return e;
}

int run_verify(const VerifyRequest& req) {
  VerifyJob job = req.job;
  job.options.dataset = parse_zone_dataset(req.dataset);
  job.names.prefix = "--";
  const VerifyJobResult r = run_verify_job(job, job_events("verify", req.quiet));
  const VerifySummary& s = r.result.summary;
  if (!reporting_rank(job.comm)) return s.interrupted ? 130 : (s.verified_nothing() ? 1 : 0);
  if (s.interrupted)
    fmt::print(stderr, "hjzones: interrupted; {}\n",
               job.csv.empty()
                   ? "the finished trials are lost (no --csv)"
                   : "the finished trials went to " + job.csv + "; continue with --resume");
  if (!job.pictures.empty()) {
    plot_verification(job.pictures, r.zone, job.options, r.result);
    fmt::print("wrote pictures to {}\n", job.pictures);
  }
  if (s.interrupted) return 130;
  if (s.verified_nothing()) {
    fmt::print(stderr, "hjzones: error: {}: no run was simulated; nothing is verified\n", job.zone);
    return 1;
  }
  return 0;
}

int run_falsify(const FalsifyRequest& req) {
  if (req.plot_count < 0) throw std::invalid_argument("--plot-count must be >= 0");
  FalsifyJob job = req.job;
  job.options.dataset = parse_zone_dataset(req.dataset);
  job.names.prefix = "--";
  const FalsifyJobResult r = run_falsify_job(job, job_events("falsify", req.quiet));
  if (reporting_rank(job.comm) && !job.pictures.empty()) {
    plot_counterexamples(job.pictures, r.zone, job.options, req.plot_count, r.result);
    fmt::print("wrote pictures to {}\n", job.pictures);
  }
  return r.result.summary.interrupted ? 130 : 0;
}

int run_tightness(const TightnessRequest& req) {
  TightnessJob job = req.job;
  job.options.dataset = parse_zone_dataset(req.dataset);
  job.names.prefix = "--";
  return run_tightness_job(job, job_events("tightness", req.quiet)).summary.interrupted ? 130 : 0;
}

int run_calibrate(const CalibrateRequest& req) {
  CalibrationJob job = req.job;
  job.names.prefix = "--";
  const CalibrationJobResult r = run_calibration_job(job, job_events("calibrate", req.quiet));
  const CalibrationSummary& s = r.summary;
  if (!reporting_rank(job.comm)) {
    const int sig = interrupt_signal();
    return s.interrupted ? 128 + (sig ? sig : SIGINT) : (s.found && s.confirmed() ? 0 : 1);
  }
  if (s.interrupted) {
    if (s.rounds.empty())
      fmt::print(stderr,
                 "hjzones: interrupted in the first round; no round finished, so nothing is "
                 "kept\n");
    else
      fmt::print(stderr,
                 "hjzones: interrupted; {} finished rounds are in {}; continue with --resume\n",
                 s.rounds.size(), r.rounds_path);
    const int sig = interrupt_signal();
    return 128 + (sig ? sig : SIGINT);
  }
  if (!s.found) {
    fmt::print(stderr, "hjzones: error: {}: no margin removed the misses ({})\n", job.zone,
               s.limit);
    return 1;
  }
  // The search's states depend on their count: the fit searches the confirmation's very states.
  if (!s.confirmed())
    fmt::print(
        "  the disjoint set has misses: calibrate {} further, fitting on them and confirming on "
        "fresh ones (--fit-seed {} --states {} --confirm-seed {})\n",
        job.out, job.options.confirm_seed, job.options.confirm_states,
        job.options.confirm_seed + 1);
  return s.confirmed() ? 0 : 1;
}

}  // namespace hjzones::cli

namespace hjzones::cli {
namespace {

// The flags verify, falsify and tightness share; `plot` (nullptr: none) the pictures' folder.
void add_check_flags(CLI::App* app, std::string& zone, std::string& dataset, bool& buffer,
                     int& threads, std::string* plot, bool& quiet) {
  app->add_option("ZONE", zone, "zone file (HDF5)")->required();
  app->add_option("--dataset", dataset, "zone (default) | baseline");
  app->add_flag("--with-buffer", buffer, "collide at collision_radius + safety_buffer");
  app->add_option("--threads", threads, "threads (0: all)")->check(threads_check());
  if (plot) app->add_option("--plot", *plot, "folder for pictures (PNG and SVG)");
  app->add_flag("--quiet", quiet, "no progress");
}

// The flags of the two-player search from each state (falsify, tightness).
void add_search_flags(CLI::App* app, int& states, PlanSearchOptions& o, std::uint64_t& seed,
                      bool& at_start) {
  app->add_option("--states", states, "states searched (default 2000)")
      ->check(CLI::Range(1, 100000000));
  app->add_flag("--at-start", at_start, "states at the maneuver's start (psi_E = 0, y_E = 0)");
  app->add_option("--pieces", o.pieces, "constant input pieces (default 4)")
      ->check(CLI::Range(1, 16));
  app->add_option("--evaluations", o.evaluations, "simulations per state (default 2000)")
      ->check(CLI::Range(100, 100000000));
  app->add_option("--seed", seed, "the states' random seed (default 1)");
}

}  // namespace

Command add_verify_command(CLI::App& app, SlabComm* ranks) {
  auto ver = std::make_shared<VerifyRequest>();
  ver->job.comm = ranks;
  VerifyJob& job = ver->job;
  VerifyOptions& o = job.options;
  CLI::App* verify = app.add_subcommand(
      "verify", "the paper's completeness protocol on a zone file (Table I: TP/TN/FP/FN)");
  add_check_flags(verify, job.zone, ver->dataset, o.safety_buffer, o.threads, &job.pictures,
                  ver->quiet);
  verify->add_option("--trials", o.trials, "initial states (default 22944)")
      ->check(CLI::Range(1, 100000000));
  verify->add_option("--headings", o.headings, "contender headings swept (default 8)")
      ->check(CLI::Range(1, 1000));
  verify->add_option("--ego-speeds", o.ego_speeds, "ego speeds swept (default 4)")
      ->check(CLI::Range(1, 1000));
  verify->add_option("--contender-speeds", o.contender_speeds, "contender speeds swept (default 3)")
      ->check(CLI::Range(1, 1000));
  verify
      ->add_option("--profiles", o.profiles,
                   "the ego's reference profiles (a_E, or the stop's deceleration), comma "
                   "separated (default: the maneuver's)")
      ->delimiter(',');
  verify->add_option("--seed", o.seed, "the lattice's random shift (default 1)");
  verify->add_option("--csv", job.csv, "every trial to this CSV file");
  verify->add_flag("--resume", job.resume,
                   "keep the trials of the --csv file of an interrupted run and do the rest");
  return {verify, [ver] { return run_verify(*ver); }};
}

Command add_calibrate_command(CLI::App& app, SlabComm* ranks) {
  auto cal = std::make_shared<CalibrateRequest>();
  cal->job.comm = ranks;
  auto dataset = std::make_shared<std::string>("zone");
  auto threads = std::make_shared<int>(0);
  CalibrationJob& job = cal->job;
  CalibrationOptions& o = job.options;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate",
      "the smallest value margin with no miss in verify and falsify, confirmed on "
      "other trials; writes the zone file with the margin applied");
  calibrate->add_option("ZONE", job.zone, "zone file (HDF5)")->required();
  calibrate->add_option("--out", job.out, "the calibrated zone file")->required();
  calibrate->add_option("--trials", o.verify.trials, "protocol trials (default 22944)")
      ->check(CLI::Range(1, 100000000));
  calibrate->add_option("--states", o.falsify.states, "searched states (default 2000)")
      ->check(CLI::Range(1, 100000000));
  calibrate->add_option("--fit-seed", o.fit_seed, "seed of the fitting set (default 1)");
  calibrate->add_option("--confirm-seed", o.confirm_seed, "seed of the confirming set (default 2)");
  calibrate
      ->add_option("--confirm-states", o.confirm_states,
                   "states the confirmation searches (default 5000: clean, they bound the rate "
                   "of missed states at 3 / 5000)")
      ->check(CLI::Range(1, 100000000));
  calibrate
      ->add_option("--per-clearance", o.per_clearance,
                   "a local margin: m(z) = a + B c(z), B m more per m of clearance c between the "
                   "vehicles, held; the rounds find a (default 0: uniform)")
      ->check(CLI::Range(0.0, max_margin_per_clearance));
  calibrate->add_option("--step", o.step, "margin increments, m (default 0.05)");
  calibrate->add_option("--max-rounds", o.max_rounds, "rounds (default 12)");
  calibrate->add_option("--max-margin", o.max_margin, "largest margin, m (default 20)");
  calibrate
      ->add_option("--dataset", *dataset,
                   "the set calibrated: zone (default) or baseline (its own margin)")
      ->check(CLI::IsMember({"zone", "baseline"}));
  calibrate->add_option("--threads", *threads, "threads (0: all)")->check(threads_check());
  calibrate->add_flag("--resume", job.resume,
                      "keep the finished rounds of an interrupted run (OUT.rounds.csv)");
  calibrate->add_flag("--quiet", cal->quiet, "no progress");
  return {calibrate, [cal, dataset, threads] {
            CalibrationOptions& options = cal->job.options;
            options.verify.threads = options.falsify.threads = *threads;
            options.dataset = parse_zone_dataset(*dataset);
            return run_calibrate(*cal);
          }};
}

Command add_falsify_command(CLI::App& app, SlabComm* ranks) {
  auto fal = std::make_shared<FalsifyRequest>();
  fal->job.comm = ranks;
  FalsifyJob& job = fal->job;
  FalsifyOptions& o = job.options;
  CLI::App* falsify = app.add_subcommand(
      "falsify", "search both vehicles' inputs for collisions from states outside a zone");
  add_check_flags(falsify, job.zone, fal->dataset, o.safety_buffer, o.threads, &job.pictures,
                  fal->quiet);
  add_search_flags(falsify, o.states, o.search, o.seed, o.at_start);
  falsify->add_option("--band", o.band, "near the boundary: 0 < V <= band (default 3)")
      ->check(number_check("--band", 0, true));
  falsify
      ->add_option("--random-share", o.random_share,
                   "share of states drawn anywhere outside (default 0.2)")
      ->check(CLI::Range(0.0, 1.0));
  falsify->add_option("--csv", job.csv, "every searched state to this CSV file");
  falsify->add_option("--counterexamples", job.counterexamples,
                      "the counterexamples and their inputs to this CSV file");
  falsify->add_option("--paths", job.paths, "the counterexamples' world paths to this CSV file");
  falsify->add_option("--plot-count", fal->plot_count, "counterexamples drawn (default 12)")
      ->check(CLI::Range(0, 100000));
  return {falsify, [fal] { return run_falsify(*fal); }};
}

Command add_tightness_command(CLI::App& app, SlabComm* ranks) {
  auto req = std::make_shared<TightnessRequest>();
  req->job.comm = ranks;
  TightnessJob& job = req->job;
  TightnessOptions& o = job.options;
  CLI::App* tightness = app.add_subcommand(
      "tightness",
      "search both vehicles' inputs for collisions from states inside a zone: how much of it a "
      "collision is shown to be possible from");
  add_check_flags(tightness, job.zone, req->dataset, o.safety_buffer, o.threads, nullptr,
                  req->quiet);
  add_search_flags(tightness, o.states, o.search, o.seed, o.at_start);
  tightness->add_option("--csv", job.csv, "every drawn state to this CSV file");
  return {tightness, [req] { return run_tightness(*req); }};
}

}  // namespace hjzones::cli
