// Constant-velocity advection x' = c (no inputs): H(x, p) = p . c.
// Exact solution of dV/ds = H: V(x, s) = l(x + c s), the sign check of docs/numerics.md.
#pragma once

#include <array>
#include <cmath>

#include "hjzones/system.hpp"

namespace hjzones::systems {

template <int N>
struct Advection {
  static constexpr int dimension = N;
  std::array<double, N> velocity{};

  template <class T>
  T hamiltonian(const Point<T, N>&, const std::array<T, N>& p) const {
    T h = 0;
    for (int i = 0; i < N; ++i) h += p[i] * T(velocity[i]);
    return h;
  }
  template <class T>
  std::array<T, N> partial_bounds(const Point<T, N>&) const {
    std::array<T, N> b;
    for (int i = 0; i < N; ++i) b[i] = T(std::abs(velocity[i]));
    return b;
  }
  // Separable (system.hpp): a drift without inputs.
  template <class T>
  std::array<RateRange<T>, N> rate_ranges(const Point<T, N>&) const {
    std::array<RateRange<T>, N> r;
    for (int i = 0; i < N; ++i) r[i] = {T(velocity[i]), T(velocity[i])};
    return r;
  }
};

}  // namespace hjzones::systems
