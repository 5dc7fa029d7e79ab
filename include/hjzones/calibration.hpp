// The calibrated value margin: the smallest margin m (metres, like the zone's value) such that the
// zone {V <= m} leaves out no state from which the completeness instruments find a collision
// that completes the maneuver, found on one set of trials and confirmed on a disjoint one. The
// last step of a complete zone, after the numerical levers (the Godunov flux, the sound sampling
// of both targets): it covers what the grid still loses, at the price of volume. A margin on the
// value, unlike a larger collision radius, also covers misses of the maneuver's part of the zone
// (the ego's completion value), and needs no new solve: the calibrated zone file holds V - m in the
// calibrated dataset (the zone's or the baseline's: each has its own margin, so that Table II's
// ratio compares two complete sets).
//
// Round r lowers the values by m_r (m_0 = 0), runs the paper's protocol (verify_zone) and the
// two-player search (falsify_zone) with the fit seed, and collects the misses a margin can cure:
// the protocol's false negatives and the search's counterexamples, except those the modelling
// box explains (a state within a cell of a box face, or a trajectory that leaves the box). With
// none, m_r is the calibrated margin, confirmed by both instruments with the confirm seed (another
// lattice shift, other searched states). Otherwise m_{r+1} = m_r + (the largest lowered value of
// a miss, rounded up to `step`), which brings every miss found inside.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hjzones/slab.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones {

struct CalibrationOptions {
  VerifyOptions verify;    // the protocol of every round (its seed is replaced by the two below)
  FalsifyOptions falsify;  // the search of every round (likewise)
  // The set calibrated: the zone (a miss: a collision that completes the maneuver from outside
  // it) or the baseline (any collision from outside it). Its dataset alone is lowered; each set
  // has a margin of its own, so that the zone/baseline ratio compares two complete sets. The
  // instruments' own `dataset` fields are replaced by this one.
  ZoneDataset dataset = ZoneDataset::Zone;
  // m per m, in [0, max_margin_per_clearance]: the margin's growth with the clearance
  // (value_margin.hpp), held fixed; the rounds find its uniform part, round r lowering the values
  // by m_r + per_clearance c(z). 0: a uniform margin.
  double per_clearance = 0;
  std::uint64_t fit_seed = 1;
  std::uint64_t confirm_seed = 2;  // != fit_seed
  // >= 1: the states the confirmation searches (each round searches falsify.states). Clean, N of
  // them bound the rate of missed states at 3 / N with 95 % confidence (the report says so):
  // 6e-4 at the default, where the rounds' 2,000 bound only 1.5e-3.
  int confirm_states = 5000;
  double step = 0.05;      // m, > 0: margin increments are whole multiples of it
  int max_rounds = 12;     // 1..100
  double max_margin = 20;  // m, > 0: give up beyond it

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
};

// The misses a margin can cure, by one run of both instruments.
struct CalibrationCheck {
  std::uint64_t seed = 0;
  // A miss whose colliding path leaves the modelling box is reported, not cured: the zone's
  // model, cut off at the box, holds no such path. Every other miss counts, a state next to a
  // face included.
  std::int64_t trials = 0, false_negatives = 0;  // the protocol's, staying inside the box
  std::int64_t box_false_negatives = 0;          // leaving the box
  double false_negative_max = 0;                 // their largest (lowered) value, 0 if none
  std::int64_t states = 0, counterexamples = 0;  // the search's, staying inside the box
  std::int64_t box_counterexamples = 0;          // leaving the box
  double counterexample_max = 0;                 // the largest (lowered) value of the former
  bool clean() const { return false_negatives == 0 && counterexamples == 0; }
  double largest_miss() const;
  std::string report() const;
};

struct CalibrationRound {
  double margin = 0;
  double zone_fraction = 0;  // of the calibrated set {V <= margin}
  CalibrationCheck fit;
  double seconds = 0;
};

struct CalibrationSummary {
  std::vector<CalibrationRound> rounds;  // the resumed ones first
  bool found = false;                    // a round was clean on the fit set
  double margin = 0;                     // its margin (the last round's if none)
  double per_clearance = 0;              // the growth held (CalibrationOptions), m per m
  std::string limit;         // when none was found and not interrupted: the limit that stopped it
  CalibrationCheck confirm;  // with the confirm seed, if found
  bool interrupted = false;  // keep_going stopped it: `rounds` are the finished ones, no verdict
  bool confirmed() const { return found && confirm.clean() && !interrupted; }
  double seconds = 0;          // of this run (the resumed rounds' own times are in them)
  std::string report() const;  // one line per round, then the verdict
};

struct CalibrationHooks {
  // Called after each finished round (for progress, and to store it for a resume); may be empty.
  std::function<void(const CalibrationRound&)> round_finished;
  // Polled often from one thread; false stops the run at once, dropping the unfinished round.
  std::function<bool()> keep_going;
  // The rounds of an earlier, interrupted run on the same zone with the same options (from
  // read_calibration_rounds): kept, not run again.
  std::vector<CalibrationRound> finished;
};

// Calibrates the options' dataset of `zone` (its values as stored: a file calibrated before is
// calibrated further). Throws std::invalid_argument for bad options, a baseline calibration of a
// file without one, or finished rounds that do not follow from this zone and these options
// (naming the first that does not). `ranks`: the ranks of a distributed job, as verify_zone's;
// every rank returns the same summary.
CalibrationSummary calibrate_zone(const ZoneFile& zone, const CalibrationOptions& options,
                                  const CalibrationHooks& hooks = {}, SlabComm* ranks = nullptr);

// The finished rounds of a calibration as a CSV file (its first line `identity`, then a header,
// then one row per round; written to PATH.tmp and renamed), so that an interrupted calibration
// continues where it stopped. Reading throws std::runtime_error naming the file and row for a
// file of another identity (another zone or options) or a malformed row.
void write_calibration_rounds(const std::string& path, const std::string& identity,
                              const std::vector<CalibrationRound>& rounds);
std::vector<CalibrationRound> read_calibration_rounds(const std::string& path,
                                                      const std::string& identity);
// The identity of a calibration of the zone file `zone_path` with `options`: what a resumed run
// must share with the interrupted one.
std::string calibration_identity(const std::string& zone_path, const CalibrationOptions& options);

// Writes `zone` to `path` (atomically) with the values of `dataset` lowered by `margin` (m(z) at
// each node), that dataset's margin attributes raised by its parts, and `calibration` (the
// summary's report) stored after the reports of earlier calibrations of the file.
void write_calibrated_zone_file(const std::string& path, const ZoneFile& zone, ZoneDataset dataset,
                                const ValueMargin& margin, const std::string& calibration);

}  // namespace hjzones
