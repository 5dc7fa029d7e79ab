// How tight a zone is: the share of its volume from which a collision is shown to be possible.
// Completeness (verification.hpp) asks that no collision start outside the zone; tightness asks
// how much of the zone could go without breaking it. States are drawn uniformly from the zone
// (uniform in the grid's box, those with V > 0 rejected), so each part of the zone is drawn in
// proportion to its volume, and from each the two-player search (PlanSearchOptions) looks for a
// collision. A collision found is a witness: the state belongs to the set the zone approximates,
// whatever the grid (the search can miss a collision but not invent one). So the witnessed
// share, at its lower confidence bound L, bounds from below how much of the zone any complete
// zone must hold, and 1 - L bounds its excess: the volume a better grid or margin could shed.
// docs/verification.md says how to read the report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hjzones/slab.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/zone.hpp"

namespace hjzones {

struct TightnessOptions {
  int states = 2000;      // drawn from the zone, >= 1
  bool at_start = false;  // at the maneuver's start (psi_E = 0, and y_E = 0 in the lane frame)
  PlanSearchOptions search;
  std::uint64_t seed = 1;
  ZoneDataset dataset = ZoneDataset::Zone;
  bool safety_buffer = false;  // collide at collision_radius + safety_buffer
  int threads = 0;             // 0: all cores; the results do not depend on it

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
};

struct TightnessState {
  std::int64_t index = 0;  // its draw: the state depends on the seed and this only
  std::vector<double> state;
  double zone_value = 0;   // V <= 0
  double raw_value = 0;    // V + m(z): before the file's value margin (value_margin.hpp)
  bool witnessed = false;  // a collision found, J <= 0 at the reference step
  double best_value = 0;   // the smallest J found (at search_step)
  // The witness's path first leaves the modelling box along this axis (Counterexample's
  // leaving_axis), -1 if it stays inside or nothing was found. A collision is possible all the
  // same: the box is the grid's, not the road's.
  int leaving_axis = -1;
  int evaluations = 0;
};

// A witness counts where its path stays inside the modelling box, as a counterexample does
// (verification.hpp): the zone is complete for that model, so only those states are ones a
// complete zone must hold. Those whose witness leaves the box first are counted apart.
struct TightnessSummary {
  std::string dataset, maneuver;
  std::int64_t states = 0;
  std::int64_t witnessed = 0;  // a witness inside the box
  std::int64_t leaving = 0;    // a witness, leaving the box first
  // The states inside the set the solve gave (V + m(z) <= 0), and those the margin added.
  std::int64_t raw_states = 0, raw_witnessed = 0, raw_leaving = 0;
  std::int64_t margin_states = 0, margin_witnessed = 0, margin_leaving = 0;
  double zone_fraction = 0;  // of the grid's nodes with V <= 0 (`hjzones volume`'s figure)
  double raw_fraction = 0;   // of those with V + m(z) <= 0
  ValueMargin margin;        // the dataset's margin in the file
  double seconds = 0;
  bool interrupted = false;

  // witnessed / states, and its one-sided 95 % lower confidence bound (binomial_lower_bound).
  double witnessed_share() const;
  double witnessed_lower_bound() const;
  // The same for the states the margin added (NaN without any).
  double margin_lower_bound() const;
  // What the margin adds to the solve's set, and the part of it any complete zone adds at least
  // (its lower bound times that; 0 without a state drawn there): fractions of the grid.
  double margin_added() const { return zone_fraction - raw_fraction; }
  double margin_needed() const;
  std::string report() const;
};

struct TightnessResult {
  std::vector<std::string> axis_names;
  std::vector<TightnessState> states;  // by index
  TightnessSummary summary;
};
// `ranks`: as verify_zone's (verification.hpp), drawn state i on rank i mod K; every rank returns
// every state. Throws std::runtime_error if no state inside the zone turns up in 200,000 draws
// (an empty zone).
TightnessResult measure_tightness(const Zone& zone, const TightnessOptions& options,
                                  const VerificationProgress& progress = {},
                                  SlabComm* ranks = nullptr);

// The one-sided lower confidence bound at level 1 - alpha on a binomial probability after k
// successes in n trials (Clopper and Pearson 1934): the p with P(X >= k | n, p) = alpha; 0 for
// k = 0. For k = n it is alpha^(1/n). Throws std::invalid_argument unless 0 <= k <= n, n >= 1
// and 0 < alpha < 1.
double binomial_lower_bound(std::int64_t k, std::int64_t n, double alpha = 0.05);

// Every drawn state to a CSV file (a header line, then one row per state; written to PATH.tmp
// and renamed); std::runtime_error naming the path on I/O failure.
void write_tightness_csv(const std::string& path, const TightnessResult& result);

}  // namespace hjzones
