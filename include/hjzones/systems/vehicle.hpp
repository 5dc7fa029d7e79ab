// Input limits of one kinematic bicycle (docs/zones.md, docs/scenarios.md) and
// the closed-form minimisations that every vehicle model's Hamiltonian is made of.
//
// A vehicle has speed v, acceleration input a and steering input delta, wheelbase d:
//   psi' = v tan(delta) / d,  |delta| <= steer_max
//   v'   = a,                 a in A(v)
// with the speed-saturated acceleration set
//   A(v) = [0, accel_max]          at v <= speed_min (+ tolerance): no reversing,
//          [accel_min, 0]          at v >= speed_max (- tolerance): no speeding,
//          [accel_min, accel_max]  otherwise.
// The tolerance is speed_tolerance() = 1e-6 (speed_max - speed_min): grid nodes sit exactly on
// the speed bounds, and a node that lands a rounding error inside must still count as on them.
// The saturation is part of the model (docs/zones.md: a vehicle cannot reverse or exceed its top
// speed): it belongs in the Hamiltonian, not in the grid's boundary extrapolation.
//
// Closed forms (both players minimise):
//   min_{|delta| <= steer_max} p v tan(delta) / d = -|p v| tan(steer_max) / d
//   min_{a in [lo, hi]} p a                       = min(p lo, p hi)
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hjzones/system.hpp"

namespace hjzones::systems {

struct VehicleLimits {
  double wheelbase = 2.8;  // m
  double accel_min = -6;   // m/s^2, <= 0
  double accel_max = 3;    // m/s^2, >= 0
  double steer_max = 0.5;  // rad, in (0, pi/2)
  double speed_min = 0;    // m/s
  double speed_max = 15;   // m/s

  // Throws std::invalid_argument naming `context` and the offending field.
  void validate(const std::string& context) const {
    auto fail = [&](const char* field, const std::string& why) {
      throw std::invalid_argument(context + ": VehicleLimits." + field + " " + why);
    };
    // Written so that NaN fails every check.
    if (!(wheelbase > 0)) fail("wheelbase", "must be > 0, got " + std::to_string(wheelbase));
    if (!(accel_min <= 0)) fail("accel_min", "must be <= 0, got " + std::to_string(accel_min));
    if (!(accel_max >= 0)) fail("accel_max", "must be >= 0, got " + std::to_string(accel_max));
    if (!(accel_min < accel_max))
      fail("accel_min", "must be < accel_max, got " + std::to_string(accel_min) +
                            " >= " + std::to_string(accel_max));
    if (!(steer_max > 0 && steer_max < std::numbers::pi / 2))
      fail("steer_max", "must be in (0, pi/2), got " + std::to_string(steer_max));
    if (!(speed_min < speed_max))
      fail("speed_min", "must be < speed_max, got " + std::to_string(speed_min) +
                            " >= " + std::to_string(speed_max));
  }

  // tan(steer_max) / wheelbase: the largest |psi'| / |v|. One trigonometric call; systems
  // cache it in their constructors.
  double turn_gain() const { return std::tan(steer_max) / wheelbase; }

  // Speeds within this distance of a speed bound count as on the bound.
  double speed_tolerance() const { return 1e-6 * (speed_max - speed_min); }
};

// The admissible acceleration interval [lo, hi] at speed v (always lo <= 0 <= hi): the rate
// range of the speed axis.
template <class T>
inline RateRange<T> admissible_accel(const VehicleLimits& l, T v) {
  // Every operand loaded before the selects, so that they compile to blends (a conditional
  // load of a member would keep the solver's per-point loop from vectorising).
  const double tol = l.speed_tolerance();
  const T lowest = T(l.speed_min + tol), highest = T(l.speed_max - tol);
  const T brake = T(l.accel_min), accel = T(l.accel_max);
  return {v <= lowest ? T(0) : brake, v >= highest ? T(0) : accel};
}

// min over |delta| <= steer_max of p v tan(delta) / d, with gain = tan(steer_max) / d.
template <class T>
inline T min_steering_term(T p, T v, T gain) {
  return -std::abs(p * v) * gain;
}

// min over a in A(v) of p a.
template <class T>
inline T min_accel_term(const VehicleLimits& l, T v, T p) {
  const RateRange<T> a = admissible_accel(l, v);
  return std::min(p * a.lo, p * a.hi);
}

// max over a in A(v) of |a|: the partial bound of the speed coordinate.
template <class T>
inline T max_abs_accel(const VehicleLimits& l, T v) {
  const RateRange<T> a = admissible_accel(l, v);
  return std::max(-a.lo, a.hi);
}

// The range of psi' = v tan(delta) / d over |delta| <= steer_max, gain = tan(steer_max) / d.
template <class T>
inline RateRange<T> steering_rate_range(T v, T gain) {
  const T m = std::abs(v) * gain;
  return {-m, m};
}

// A minimiser of p a over A(v); 0 (always admissible) where p = 0.
template <class T>
inline T argmin_accel(const VehicleLimits& l, T v, T p) {
  const RateRange<T> a = admissible_accel(l, v);
  return p > T(0) ? a.lo : p < T(0) ? a.hi : T(0);
}

// A minimiser of p v tan(delta) over |delta| <= steer_max; 0 where p v = 0.
template <class T>
inline T argmin_steer(const VehicleLimits& l, T v, T p) {
  const T c = p * v;
  return c > T(0) ? T(-l.steer_max) : c < T(0) ? T(l.steer_max) : T(0);
}

// The inputs of one vehicle.
template <class T>
struct VehicleInputs {
  T accel;
  T steer;
};

// The inputs of both vehicles of a joint model.
template <class T>
struct JointInputs {
  VehicleInputs<T> ego;
  VehicleInputs<T> contender;
};

}  // namespace hjzones::systems
