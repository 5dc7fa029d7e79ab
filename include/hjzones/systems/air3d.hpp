// The air3D pursuit-evasion game (Mitchell, Bayen & Tomlin, IEEE TAC 50(7), 2005), in the
// evader's frame: state (x, y, psi) = pursuer position and heading relative to the evader.
//   x'   = -v_e + v_p cos(psi) + a y
//   y'   =        v_p sin(psi) - a x
//   psi' = b - a
// evader turn rate |a| <= evader_turn_rate, pursuer turn rate |b| <= pursuer_turn_rate.
// Target: capture, sqrt(x^2 + y^2) <= capture_radius. By default the evader maximises
// (escapes) and the pursuer minimises (captures), so the value's zero sub-level set is the
// set from which capture cannot be avoided. The inputs enter as a (p_x y - p_y x - p_psi) and
// b p_psi, so
//   H = p_x (-v_e + v_p cos psi) + p_y v_p sin psi
//       +/- w_a |p_x y - p_y x - p_psi|  -/+ w_b |p_psi|   (signs by each player's objective).
#pragma once

#include <array>
#include <cmath>

#include "hjzones/system.hpp"

namespace hjzones::systems {

struct Air3D {
  static constexpr int dimension = 3;
  double evader_speed = 5.0;
  double pursuer_speed = 5.0;
  double evader_turn_rate = 1.0;
  double pursuer_turn_rate = 1.0;
  double capture_radius = 5.0;
  Objective evader = Objective::Maximise;
  Objective pursuer = Objective::Minimise;

  template <class T>
  T hamiltonian(const Point<T, 3>& x, const std::array<T, 3>& p) const {
    const T ca = p[0] * x.x[1] - p[1] * x.x[0] - p[2];  // coefficient of a
    return p[0] * (T(pursuer_speed) * x.cos[2] - T(evader_speed)) +
           p[1] * T(pursuer_speed) * x.sin[2] + optimise_bounded(evader, ca, T(evader_turn_rate)) +
           optimise_bounded(pursuer, p[2], T(pursuer_turn_rate));
  }
  template <class T>
  std::array<T, 3> partial_bounds(const Point<T, 3>& x) const {
    const T wa = T(evader_turn_rate);
    return {std::abs(T(pursuer_speed) * x.cos[2] - T(evader_speed)) + wa * std::abs(x.x[1]),
            T(pursuer_speed) * std::abs(x.sin[2]) + wa * std::abs(x.x[0]),
            wa + T(pursuer_turn_rate)};
  }
  // Capture set level function: distance to the evader minus the capture radius.
  template <class T>
  T target(T x, T y) const {
    return std::sqrt(x * x + y * y) - T(capture_radius);
  }
};

}  // namespace hjzones::systems
