// A value margin: the zone is {V <= m(z)} rather than {V <= 0}, with
//   m(z) = uniform + per_clearance * c(z),   c(z) = max(0, d(z) - r_col),
// d(z) the centre distance of the joint state z and r_col the scenario's collision radius (no
// buffer, no cell margin): c is how far the two vehicles are from touching. A uniform margin
// covers the grid's worst error everywhere; the grid's error grows with the transport that
// brought a collision to z (docs/results.md: the misses that set the turn's margins start 8-70 m
// out and collide at the horizon), so a margin that grows with the clearance keeps the zone
// tight near the ego, where a perception system most needs it, for the same completeness
// (calibration.hpp finds `uniform` for a given `per_clearance`).
#pragma once

#include <string>

namespace hjzones {

// The largest value margin (m) a scenario, a zone file or a calibration may hold: 10 km, far
// beyond any box's size (a larger one puts every state of the box inside).
inline constexpr double max_value_margin = 1e4;
// The largest growth per metre of clearance: 1 m/m (beyond it the margin outgrows the distance
// itself and the zone holds every state whose contender is within reach at all).
inline constexpr double max_margin_per_clearance = 1;

struct ValueMargin {
  double uniform = 0;        // m, in [0, max_value_margin]
  double per_clearance = 0;  // m per m of clearance, in [0, max_margin_per_clearance]

  double at(double clearance) const { return uniform + per_clearance * clearance; }
  // Margins applied one after the other add part by part (a file calibrated further).
  ValueMargin operator+(const ValueMargin& o) const {
    return {uniform + o.uniform, per_clearance + o.per_clearance};
  }
  bool operator==(const ValueMargin&) const = default;
  // "4.05 m" for a uniform margin, "2.00 m + 0.05 c" for a local one.
  std::string describe() const;
};

}  // namespace hjzones
