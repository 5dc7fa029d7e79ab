// Dubins car, state (x, y, theta), theta periodic:
//   x' = v cos(theta),  y' = v sin(theta),  theta' = u,  |u| <= turn_rate.
// H(x, p) = v (p_x cos theta + p_y sin theta) + opt_u p_theta u
//         = v (p_x cos theta + p_y sin theta) -/+ turn_rate |p_theta|.
#pragma once

#include <array>
#include <cmath>

#include "hjzones/system.hpp"

namespace hjzones::systems {

struct DubinsCar {
  static constexpr int dimension = 3;
  double speed = 1.0;
  double turn_rate = 1.0;
  Objective objective = Objective::Minimise;

  template <class T>
  T hamiltonian(const Point<T, 3>& x, const std::array<T, 3>& p) const {
    return T(speed) * (p[0] * x.cos[2] + p[1] * x.sin[2]) +
           optimise_bounded(objective, p[2], T(turn_rate));
  }
  template <class T>
  std::array<T, 3> partial_bounds(const Point<T, 3>& x) const {
    return {T(speed) * std::abs(x.cos[2]), T(speed) * std::abs(x.sin[2]), T(turn_rate)};
  }
  // The optimal turn rate; 0 where p_theta = 0 (any input is optimal there).
  template <class T>
  std::array<T, 1> optimal_inputs(const Point<T, 3>&, const std::array<T, 3>& p) const {
    const T s = p[2] > T(0) ? T(1) : p[2] < T(0) ? T(-1) : T(0);
    return {objective == Objective::Minimise ? -T(turn_rate) * s : T(turn_rate) * s};
  }
};

}  // namespace hjzones::systems
