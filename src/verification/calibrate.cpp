#include "hjzones/calibration.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <optional>
#include <span>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "hjzones/value_file.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zones.hpp"
#include "io/text_file.hpp"

namespace hjzones {

void CalibrationOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("CalibrationOptions.{} {}", field, why));
  };
  verify.validate();
  falsify.validate();
  if (fit_seed == confirm_seed)
    fail("confirm_seed", fmt::format("must differ from fit_seed, both are {}", fit_seed));
  if (confirm_states < 1)
    fail("confirm_states", fmt::format("must be >= 1, got {}", confirm_states));
  if (!(step > 0 && std::isfinite(step))) fail("step", fmt::format("must be > 0 m, got {}", step));
  if (max_rounds < 1 || max_rounds > 100)
    fail("max_rounds", fmt::format("must be in [1, 100], got {}", max_rounds));
  if (!(per_clearance >= 0 && per_clearance <= max_margin_per_clearance))
    fail("per_clearance", fmt::format("must be in [0, {}] m per m, got {}",
                                      max_margin_per_clearance, per_clearance));
  if (!(max_margin > 0 && max_margin <= max_value_margin))
    fail("max_margin", fmt::format("must be in (0, {}] m, got {}", max_value_margin, max_margin));
}

double CalibrationCheck::largest_miss() const {
  return std::max(false_negatives ? false_negative_max : 0.0,
                  counterexamples ? counterexample_max : 0.0);
}

std::string CalibrationCheck::report() const {
  return fmt::format(
      "protocol (seed {}): {} of {} trials missed (largest value {:.2f}; {} more leaving the "
      "box); search: {} of {} states missed (largest value {:.2f}; {} more leaving the box)",
      seed, false_negatives, trials, false_negative_max, box_false_negatives, counterexamples,
      states, counterexample_max, box_counterexamples);
}

namespace {

// The calibrated dataset's values.
const std::vector<float>& values_of(const ZoneFile& zone, ZoneDataset d) {
  return d == ZoneDataset::Zone ? zone.zone : zone.baseline;
}

// Both instruments on `zone` (its values already lowered), with `seed`, the search from `states`
// states; nothing if `keep_going` stopped them.
std::optional<CalibrationCheck> check(const Zone& zone, const CalibrationOptions& o,
                                      std::uint64_t seed, int states,
                                      const std::function<bool()>& keep_going, SlabComm* ranks) {
  const VerificationProgress progress = [&](std::int64_t, std::int64_t) {
    return !keep_going || keep_going();
  };
  CalibrationCheck c;
  c.seed = seed;
  VerifyOptions vo = o.verify;
  vo.seed = seed;
  vo.dataset = o.dataset;
  const VerifySummary v = verify_zone(zone, vo, progress, {}, ranks).summary;
  if (v.interrupted) return std::nullopt;
  if (v.verified_nothing())
    throw std::runtime_error(fmt::format(
        "calibrate: the protocol (seed {}) simulated no run: in none of its {} trials does the "
        "ego complete the maneuver with the profiles given",
        seed, v.trials));
  c.trials = v.trials;
  c.box_false_negatives = v.leaving_false_negatives;
  c.false_negatives = v.counts[int(TrialClass::FalseNegative)] - v.leaving_false_negatives;
  c.false_negative_max = c.false_negatives ? v.inside_false_negative_max : 0.0;
  // A set that fills its grid leaves no state outside to search from.
  const std::span<const float> values = zone.values(o.dataset);
  if (std::none_of(values.begin(), values.end(), [](float x) { return x > 0; })) return c;
  FalsifyOptions fo = o.falsify;
  fo.seed = seed;
  fo.states = states;
  fo.dataset = o.dataset;
  const FalsifyResult r = falsify_zone(zone, fo, progress, ranks);
  if (r.summary.interrupted) return std::nullopt;
  c.states = r.summary.states;
  for (const Counterexample& ce : r.counterexamples) {
    if (ce.leaves_box()) {
      ++c.box_counterexamples;
    } else {
      ++c.counterexamples;
      c.counterexample_max = std::max(c.counterexample_max, ce.zone_value);
    }
  }
  return c;
}

// The margin of the round after one with these misses.
double next_margin(const CalibrationRound& r, double step) {
  return r.margin + std::max(step, std::ceil(r.fit.largest_miss() / step) * step);
}

// Throws unless `finished` is what this run would have computed first (the margins chain, the
// seed, the first round's set fraction: the dataset's own values).
void check_finished(const std::vector<CalibrationRound>& finished, const ZoneFile& zone,
                    const CalibrationOptions& o) {
  double margin = 0;
  for (std::size_t r = 0; r < finished.size(); ++r) {
    const CalibrationRound& f = finished[r];
    auto fail = [&](const std::string& why) {
      throw std::invalid_argument(
          fmt::format("finished calibration round {} does not belong to this zone and these "
                      "options: {}",
                      r + 1, why));
    };
    if (f.margin != margin) fail(fmt::format("margin {} m, expected {} m", f.margin, margin));
    if (f.fit.seed != o.fit_seed) fail(fmt::format("seed {}, expected {}", f.fit.seed, o.fit_seed));
    if (f.fit.clean() && r + 1 != finished.size()) fail("a clean round that is not the last");
    const double own = zone_fraction(values_of(zone, o.dataset));
    if (r == 0 && f.zone_fraction != own)
      fail(fmt::format("{} fraction {}, the {}'s is {}", to_string(o.dataset), f.zone_fraction,
                       to_string(o.dataset), own));
    margin = next_margin(f, o.step);
  }
}

// The calibrated dataset lowered by `margin`, the other as it is (it has a margin of its own).
ZoneFile lowered(const ZoneFile& zone, const ValueMargin& margin, ZoneDataset d) {
  ZoneFile z = zone;
  const bool base = d == ZoneDataset::Baseline;
  lower_by_margin(z.scenario, base ? z.baseline : z.zone, margin);
  ValueMargin& held = base ? z.baseline_value_margin : z.value_margin;
  held = held + margin;
  return z;
}
ZoneFile lowered(const ZoneFile& zone, double uniform, const CalibrationOptions& o) {
  return lowered(zone, ValueMargin{uniform, o.per_clearance}, o.dataset);
}

}  // namespace

std::string CalibrationSummary::report() const {
  auto with_growth = [&](double a) { return ValueMargin{a, per_clearance}.describe(); };
  std::string s;
  for (std::size_t r = 0; r < rounds.size(); ++r)
    s += fmt::format("round {}: margin {}, zone {:.2f} % of the grid, {:.0f} s; {}\n", r + 1,
                     with_growth(rounds[r].margin), 100 * rounds[r].zone_fraction,
                     rounds[r].seconds, rounds[r].fit.report());
  if (interrupted)
    return s + (found
                    ? fmt::format("interrupted while confirming the margin {}", with_growth(margin))
                    : std::string("interrupted before a margin removed the misses"));
  if (!found)
    return s +
           fmt::format("no margin up to {} removed the misses ({})", with_growth(margin), limit);
  s += fmt::format("calibrated margin {}; confirmation: {}\n", with_growth(margin),
                   confirm.report());
  if (!confirmed()) return s + "NOT confirmed: the disjoint set still has misses";
  // Clean: the rule of three, the 95 % upper bound on a miss's rate after N clean draws.
  auto bound = [](std::int64_t n) { return n > 0 ? fmt::format("{:.1e}", 3.0 / double(n)) : "-"; };
  return s + fmt::format(
                 "confirmed: no miss on the disjoint set (95 % upper bounds on the miss rates: {} "
                 "per trial, {} per searched state)",
                 bound(confirm.trials), bound(confirm.states));
}

CalibrationSummary calibrate_zone(const ZoneFile& zone, const CalibrationOptions& options,
                                  const CalibrationHooks& hooks, SlabComm* ranks) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  options.validate();
  if (options.dataset == ZoneDataset::Baseline && zone.baseline.empty())
    throw std::invalid_argument(
        "CalibrationOptions.dataset is \"baseline\" but the zone file has no baseline (compute "
        "it with --baseline)");
  check_finished(hooks.finished, zone, options);
  CalibrationSummary out;
  out.per_clearance = options.per_clearance;
  out.rounds = hooks.finished;
  auto finish = [&](bool interrupted) {
    out.interrupted = interrupted;
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  };
  double margin = out.rounds.empty() ? 0 : next_margin(out.rounds.back(), options.step);
  for (;;) {
    if (!out.rounds.empty()) {
      const CalibrationRound& last = out.rounds.back();
      out.margin = last.margin;
      if (last.fit.clean()) {
        out.found = true;
        const auto confirm =
            check(Zone(lowered(zone, last.margin, options)), options, options.confirm_seed,
                  options.confirm_states, hooks.keep_going, ranks);
        if (!confirm) return finish(true);
        out.confirm = *confirm;
        return finish(false);
      }
    }
    if (int(out.rounds.size()) >= options.max_rounds) {
      out.limit = fmt::format("max_rounds = {} rounds run", options.max_rounds);
      return finish(false);
    }
    if (margin > options.max_margin) {
      out.limit = fmt::format("the next round's margin {:.2f} m exceeds max_margin = {:.2f} m",
                              margin, options.max_margin);
      return finish(false);
    }
    const auto round_start = Clock::now();
    const Zone z(lowered(zone, margin, options));
    CalibrationRound round;
    round.margin = margin;
    round.zone_fraction = zone_fraction(z.values(options.dataset));
    const auto fit =
        check(z, options, options.fit_seed, options.falsify.states, hooks.keep_going, ranks);
    if (!fit) return finish(true);
    round.fit = *fit;
    round.seconds = std::chrono::duration<double>(Clock::now() - round_start).count();
    out.rounds.push_back(round);
    if (hooks.round_finished) hooks.round_finished(round);
    margin = next_margin(round, options.step);
  }
}

void write_calibrated_zone_file(const std::string& path, const ZoneFile& zone, ZoneDataset dataset,
                                const ValueMargin& margin, const std::string& calibration) {
  if (dataset == ZoneDataset::Baseline && zone.baseline.empty())
    throw std::invalid_argument("write_calibrated_zone_file: the zone file has no baseline");
  ZoneFile z = lowered(zone, margin, dataset);
  // A file calibrated before keeps that report too: each margin it holds is the sum of its own.
  const std::string report = fmt::format("{} dataset: {}", to_string(dataset), calibration);
  std::string& reports = z.header.attributes[zone_file::calibration_attribute];
  reports = reports.empty() ? report : reports + "\nthen, calibrated further:\n" + report;
  write_zone_file(path, z);
}

std::string calibration_identity(const std::string& zone_path, const CalibrationOptions& o) {
  const VerifyOptions& v = o.verify;
  const FalsifyOptions& f = o.falsify;
  std::string profiles;
  for (double p : v.profiles) profiles += fmt::format(" {}", p);
  return fmt::format(
      "# calibration of {}: trials {}, headings {}, ego speeds {}, contender speeds {}, "
      "profiles [{}], safety buffer {}; states {}, band {}, random share {}, at start {}, pieces "
      "{}, evaluations {}, search step {}, search margin {}; fit seed {}, confirm seed {}, step "
      "{}; "
      "dataset {}{}",
      zone_path, v.trials, v.headings, v.ego_speeds, v.contender_speeds, profiles,
      int(v.safety_buffer), f.states, f.band, f.random_share, int(f.at_start), f.search.pieces,
      f.search.evaluations, f.search.search_step, f.search.margin, o.fit_seed, o.confirm_seed,
      o.step, to_string(o.dataset),
      o.per_clearance == 0 ? std::string() : fmt::format("; per clearance {}", o.per_clearance));
}

namespace {
constexpr const char* rounds_header =
    "round,margin,zone_fraction,seconds,seed,trials,false_negatives,box_false_negatives,"
    "false_negative_max,states,counterexamples,box_counterexamples,counterexample_max";
}  // namespace

void write_calibration_rounds(const std::string& path, const std::string& identity,
                              const std::vector<CalibrationRound>& rounds) {
  detail::write_text_atomically(path, [&](std::FILE* f) {
    fmt::print(f, "{}\n{}\n", identity, rounds_header);
    for (std::size_t r = 0; r < rounds.size(); ++r) {
      const CalibrationRound& x = rounds[r];
      const CalibrationCheck& c = x.fit;
      // Shortest round-trip formatting: a resumed run continues from the very same margins.
      fmt::print(f, "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r + 1, x.margin, x.zone_fraction,
                 x.seconds, c.seed, c.trials, c.false_negatives, c.box_false_negatives,
                 c.false_negative_max, c.states, c.counterexamples, c.box_counterexamples,
                 c.counterexample_max);
    }
  });
}

std::vector<CalibrationRound> read_calibration_rounds(const std::string& path,
                                                      const std::string& identity) {
  detail::TextLines in(path);
  std::string line;
  in.next(line);
  if (line != identity)
    throw std::runtime_error(fmt::format(
        "{}:1: written for another zone or other options (it says '{}', this run is '{}')", path,
        line, identity));
  in.next(line);
  const std::vector<std::string> head = detail::split_csv_line(line);
  if (line != rounds_header)
    throw std::runtime_error(fmt::format("{}:2: not a calibration rounds header", path));
  std::vector<CalibrationRound> out;
  while (in.next(line)) {
    const int row = in.row();
    const std::vector<std::string> f = detail::split_csv_line(line);
    if (f.size() != head.size())
      throw std::runtime_error(fmt::format("{}:{}: {} columns, expected {} (a truncated file?)",
                                           path, row, f.size(), head.size()));
    auto number = [&](std::size_t k) { return detail::csv_number(path, row, head[k], f[k]); };
    auto count = [&](std::size_t k) { return std::int64_t(number(k)); };
    CalibrationRound x;
    x.margin = number(1), x.zone_fraction = number(2), x.seconds = number(3);
    CalibrationCheck& c = x.fit;
    if (std::from_chars(f[4].data(), f[4].data() + f[4].size(), c.seed).ptr !=
        f[4].data() + f[4].size())
      throw std::runtime_error(
          fmt::format("{}:{}: column 'seed': not a seed: '{}'", path, row, f[4]));
    c.trials = count(5), c.false_negatives = count(6), c.box_false_negatives = count(7);
    c.false_negative_max = number(8);
    c.states = count(9), c.counterexamples = count(10), c.box_counterexamples = count(11);
    c.counterexample_max = number(12);
    out.push_back(x);
  }
  return out;
}

}  // namespace hjzones
