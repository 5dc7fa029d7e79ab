// Planar single integrator x' = u, |u| <= speed (Euclidean norm).
// H(x, p) = min_u p . u = -speed |p| (or +speed |p| when the input maximises).
// Reach tube of a disc of radius r with l = |x| - r: V(x, s) = |x| - r - speed s.
#pragma once

#include <array>
#include <cmath>

#include "hjzones/system.hpp"

namespace hjzones::systems {

struct SingleIntegrator {
  static constexpr int dimension = 2;
  double speed = 1.0;
  Objective objective = Objective::Minimise;

  template <class T>
  T hamiltonian(const Point<T, 2>&, const std::array<T, 2>& p) const {
    const T norm = std::sqrt(p[0] * p[0] + p[1] * p[1]);
    return objective == Objective::Minimise ? -T(speed) * norm : T(speed) * norm;
  }
  template <class T>
  std::array<T, 2> partial_bounds(const Point<T, 2>&) const {
    return {T(speed), T(speed)};
  }
  // The optimal velocity: -speed p / |p| (minimising), zero when p = 0.
  template <class T>
  std::array<T, 2> optimal_inputs(const Point<T, 2>&, const std::array<T, 2>& p) const {
    const T norm = std::sqrt(p[0] * p[0] + p[1] * p[1]);
    if (norm == T(0)) return {T(0), T(0)};
    const T s = (objective == Objective::Minimise ? -T(speed) : T(speed)) / norm;
    return {s * p[0], s * p[1]};
  }
};

}  // namespace hjzones::systems
