// Benchmark systems: two vehicle-pair models of the size real perception-zone problems have.
//
// TurnJoint6D, state (x_R, y_R, psi_E, psi_C, v_E, v_C): the other car C relative to the ego
// car E (positions in a fixed frame), each with heading psi and speed v:
//   x_R'   = v_C cos psi_C - v_E cos psi_E
//   y_R'   = v_C sin psi_C - v_E sin psi_E
//   psi_E' = v_E kappa                       (the ego follows a curve of constant curvature)
//   psi_C' = v_C tan(delta_C) / d,  |delta_C| <= max_steer   (kinematic bicycle, wheelbase d)
//   v_E'   = a_E,  v_C' = a_C,      a in [a_min, a_max]
// Both players minimise, so
//   H = p1 (v_C cC - v_E cE) + p2 (v_C sC - v_E sE) + p3 v_E kappa - |p4 v_C| tan(max_steer) / d
//       + min(p5 a_min, p5 a_max) + min(p6 a_min, p6 a_max).
// TurnJoint5D drops the ego heading: the ego drives straight along x,
//   x_R' = v_C cos psi_C - v_E,  y_R' = v_C sin psi_C,  psi_C', v_E', v_C' as above.
// partial_bounds: max over the inputs of |f_i|.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "hjzones/system.hpp"

namespace hjzones::bench_systems {

// tan(0.5) / 2.8: the largest |psi_C'| / v_C (max steering angle 0.5 rad, wheelbase 2.8 m).
// A parameter, not computed per point: tan is no constant expression, and a call per
// Hamiltonian evaluation would stop the kernel's loop from vectorising.
inline const double default_yaw_gain = std::tan(0.5) / 2.8;

// min over a in [lo, hi] of p a.
template <class T>
inline T min_over_interval(T p, T lo, T hi) {
  return std::min(p * lo, p * hi);
}

struct TurnJoint6D {
  static constexpr int dimension = 6;
  double kappa = 1.0 / 20;             // ego path curvature, 1/m
  double yaw_gain = default_yaw_gain;  // tan(max_steer) / wheelbase, 1/m
  double a_min = -6.0;                 // m/s^2, both cars
  double a_max = 3.0;

  template <class T>
  T hamiltonian(const Point<T, 6>& x, const std::array<T, 6>& p) const {
    const T ve = x.x[4], vc = x.x[5];
    const T lo = T(a_min), hi = T(a_max);
    return p[0] * (vc * x.cos[3] - ve * x.cos[2]) + p[1] * (vc * x.sin[3] - ve * x.sin[2]) +
           p[2] * ve * T(kappa) - std::abs(p[3] * vc) * T(yaw_gain) +
           min_over_interval(p[4], lo, hi) + min_over_interval(p[5], lo, hi);
  }
  template <class T>
  std::array<T, 6> partial_bounds(const Point<T, 6>& x) const {
    const T ve = x.x[4], vc = x.x[5];
    const T a = T(std::max(std::abs(a_min), std::abs(a_max)));
    return {std::abs(vc * x.cos[3] - ve * x.cos[2]),
            std::abs(vc * x.sin[3] - ve * x.sin[2]),
            std::abs(ve) * T(kappa),
            std::abs(vc) * T(yaw_gain),
            a,
            a};
  }
};

struct TurnJoint5D {
  static constexpr int dimension = 5;  // (x_R, y_R, psi_C, v_E, v_C)
  double yaw_gain = default_yaw_gain;
  double a_min = -6.0;
  double a_max = 3.0;

  template <class T>
  T hamiltonian(const Point<T, 5>& x, const std::array<T, 5>& p) const {
    const T ve = x.x[3], vc = x.x[4];
    const T lo = T(a_min), hi = T(a_max);
    return p[0] * (vc * x.cos[2] - ve) + p[1] * vc * x.sin[2] - std::abs(p[2] * vc) * T(yaw_gain) +
           min_over_interval(p[3], lo, hi) + min_over_interval(p[4], lo, hi);
  }
  template <class T>
  std::array<T, 5> partial_bounds(const Point<T, 5>& x) const {
    const T ve = x.x[3], vc = x.x[4];
    const T a = T(std::max(std::abs(a_min), std::abs(a_max)));
    return {std::abs(vc * x.cos[2] - ve), std::abs(vc * x.sin[2]), std::abs(vc) * T(yaw_gain), a,
            a};
  }
};

}  // namespace hjzones::bench_systems
