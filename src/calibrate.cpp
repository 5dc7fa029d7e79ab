#include "hjzones/calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "hjzones/value_file.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {

void CalibrationOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("CalibrationOptions.{} {}", field, why));
  };
  verify.validate();
  falsify.validate();
  if (fit_seed == confirm_seed)
    fail("confirm_seed", fmt::format("must differ from fit_seed, both are {}", fit_seed));
  if (!(step > 0 && std::isfinite(step))) fail("step", fmt::format("must be > 0 m, got {}", step));
  if (max_rounds < 1 || max_rounds > 100)
    fail("max_rounds", fmt::format("must be in [1, 100], got {}", max_rounds));
  if (!(max_margin > 0 && std::isfinite(max_margin)))
    fail("max_margin", fmt::format("must be > 0 m, got {}", max_margin));
}

double CalibrationCheck::largest_miss() const {
  return std::max(false_negatives ? false_negative_max : 0.0,
                  counterexamples ? counterexample_max : 0.0);
}

std::string CalibrationCheck::report() const {
  return fmt::format(
      "protocol (seed {}): {} of {} trials missed (largest value {:.2f}; {} more at a box face); "
      "search: {} of {} states missed (largest value {:.2f}; {} more explained by the box)",
      seed, false_negatives, trials, false_negative_max, face_false_negatives, counterexamples,
      states, counterexample_max, box_counterexamples);
}

namespace {

// Both instruments on `zone` (its values already lowered), with `seed`.
CalibrationCheck check(const ZoneFile& zone, const CalibrationOptions& o, std::uint64_t seed) {
  CalibrationCheck c;
  c.seed = seed;
  VerifyOptions vo = o.verify;
  vo.seed = seed;
  vo.dataset = ZoneDataset::Zone;
  const VerifySummary v = verify_zone(zone, vo).summary;
  c.trials = v.trials;
  c.face_false_negatives = v.face_false_negatives;
  c.false_negatives = v.counts[int(TrialClass::FalseNegative)] - v.face_false_negatives;
  c.false_negative_max = c.false_negatives ? v.inner_false_negative_max : 0.0;
  // A zone that fills its grid leaves no state outside to search from.
  if (std::none_of(zone.zone.begin(), zone.zone.end(), [](float x) { return x > 0; })) return c;
  FalsifyOptions fo = o.falsify;
  fo.seed = seed;
  fo.dataset = ZoneDataset::Zone;
  const FalsifyResult r = falsify_zone(zone, fo);
  c.states = r.summary.states;
  for (const Counterexample& ce : r.counterexamples) {
    if (ce.leaves_box || r.searched[std::size_t(ce.searched)].at_box_face) {
      ++c.box_counterexamples;
    } else {
      ++c.counterexamples;
      c.counterexample_max = std::max(c.counterexample_max, ce.zone_value);
    }
  }
  return c;
}

// Both datasets lowered alike, so that the zone/baseline ratio compares like with like.
ZoneFile lowered(const ZoneFile& zone, double margin) {
  ZoneFile z = zone;
  ZoneValues values{std::move(z.zone), std::move(z.baseline), {}};
  lower_values(values, margin);
  z.zone = std::move(values.zone), z.baseline = std::move(values.baseline);
  return z;
}

}  // namespace

std::string CalibrationSummary::report() const {
  std::string s;
  for (std::size_t r = 0; r < rounds.size(); ++r)
    s += fmt::format("round {}: margin {:.2f} m, zone {:.2f} % of the grid, {:.0f} s; {}\n", r + 1,
                     rounds[r].margin, 100 * rounds[r].zone_fraction, rounds[r].seconds,
                     rounds[r].fit.report());
  if (!found) return s + fmt::format("no margin up to {:.2f} m removed the misses", margin);
  s += fmt::format("calibrated margin {:.2f} m; confirmation: {}\n", margin, confirm.report());
  return s + (confirmed() ? "confirmed: no miss on the disjoint set"
                          : "NOT confirmed: the disjoint set still has misses");
}

CalibrationSummary calibrate_zone(const ZoneFile& zone, const CalibrationOptions& options,
                                  const CalibrationProgress& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  options.validate();
  CalibrationSummary out;
  double margin = 0;
  for (int r = 0; r < options.max_rounds && margin <= options.max_margin; ++r) {
    const auto round_start = Clock::now();
    const ZoneFile z = lowered(zone, margin);
    CalibrationRound round;
    round.margin = margin;
    round.zone_fraction = zone_fraction(z.zone);
    round.fit = check(z, options, options.fit_seed);
    round.seconds = std::chrono::duration<double>(Clock::now() - round_start).count();
    out.rounds.push_back(round);
    if (progress) progress(round);
    out.margin = margin;
    if (round.fit.clean()) {
      out.found = true;
      out.confirm = check(z, options, options.confirm_seed);
      break;
    }
    margin +=
        std::max(options.step, std::ceil(round.fit.largest_miss() / options.step) * options.step);
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

void write_calibrated_zone_file(const std::string& path, const ZoneFile& zone, double margin,
                                const std::string& calibration) {
  using namespace zone_file;
  ValueFileContents h = zone.header;
  h.datasets.clear();
  h.attributes[value_margin_attribute] = fmt::format("{}", zone.value_margin + margin);
  h.attributes[calibration_attribute] = calibration;
  const ZoneFile z = lowered(zone, margin);
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{value_dataset, z.zone}};
  if (!z.baseline.empty()) arrays.emplace_back(baseline_dataset, z.baseline);
  write_value_file(path, h, arrays);
}

}  // namespace hjzones
