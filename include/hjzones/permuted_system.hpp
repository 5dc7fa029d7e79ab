// A system whose grid stores the axes in another order: storage axis k holds the system's
// axis Order[k]. The permutation is a compile-time constant, so after inlining it costs
// nothing; it lets the longest axis be the contiguous one (the solver's inner loop runs along
// the last storage axis, and a short last axis leaves it too short to vectorise or to
// amortise the per-line work).
#pragma once

#include <array>

#include "hjzones/system.hpp"

namespace hjzones {

template <class Sys, std::array<int, Sys::dimension> Order>
struct PermutedSystem {
  static constexpr int dimension = Sys::dimension;
  static constexpr int N = dimension;
  Sys system;
  // The system's drift axes (system.hpp), in storage order; none if it declares none.
  static constexpr std::array<bool, N> drift_axes = [] {
    std::array<bool, N> d{};
    if constexpr (requires { Sys::drift_axes; })
      for (int k = 0; k < N; ++k) d[std::size_t(k)] = Sys::drift_axes[std::size_t(Order[k])];
    return d;
  }();

  template <class T>
  static Point<T, N> to_system(const Point<T, N>& q) {
    Point<T, N> r;
    for (int k = 0; k < N; ++k) {
      r.x[Order[k]] = q.x[k];
      r.sin[Order[k]] = q.sin[k];
      r.cos[Order[k]] = q.cos[k];
    }
    return r;
  }
  template <class T>
  T hamiltonian(const Point<T, N>& q, const std::array<T, N>& p) const {
    std::array<T, N> ps;
    for (int k = 0; k < N; ++k) ps[Order[k]] = p[k];
    return system.template hamiltonian<T>(to_system(q), ps);
  }
  template <class T>
  std::array<T, N> partial_bounds(const Point<T, N>& q) const {
    const std::array<T, N> b = system.template partial_bounds<T>(to_system(q));
    std::array<T, N> out;
    for (int k = 0; k < N; ++k) out[k] = b[Order[k]];
    return out;
  }
  template <class T>
  requires SeparableSystem<Sys, T> std::array<RateRange<T>, N> rate_ranges(const Point<T, N>& q)
  const {
    const std::array<RateRange<T>, N> r = system.template rate_ranges<T>(to_system(q));
    // Member by member: GCC's vectoriser gives up on a whole-struct copy ("more than one data
    // ref in stmt"), which left every Godunov line loop of a permuted system scalar.
    std::array<RateRange<T>, N> out;
    for (int k = 0; k < N; ++k) out[k].lo = r[Order[k]].lo, out[k].hi = r[Order[k]].hi;
    return out;
  }
};

// Storage position of each system axis: inverse(Order)[Order[k]] = k.
template <std::size_t N>
constexpr std::array<int, N> inverse_order(const std::array<int, N>& order) {
  std::array<int, N> inv{};
  for (std::size_t k = 0; k < N; ++k) inv[order[k]] = int(k);
  return inv;
}

}  // namespace hjzones
