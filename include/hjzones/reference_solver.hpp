// A plain, single-threaded, point-by-point evaluation of the right-hand side F(u) (Lax-Friedrichs
// or Godunov) and one explicit Euler stage. It gathers each stencil through index arithmetic and
// the shared boundary policy (boundary.hpp), with no line buffers and no tables, and applies each
// scheme's per-point formula (derivatives_at_point): the slow and obvious reference that tests
// compare the fast kernel with, and that benchmarks put next to it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "hjzones/boundary.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/schemes.hpp"
#include "hjzones/system.hpp"

namespace hjzones::reference {

// u at `idx` displaced by `o` nodes along axis k, by the boundary policy beyond the grid.
template <class T, int N>
T shifted_value(const Grid<N>& grid, std::span<const T> u, std::array<int, N> idx, int k, int o,
                Boundary b) {
  auto at = [&](int j) {
    idx[k] = j;
    return u[grid.flat_index(idx)];
  };
  return boundary_value<T>(boundary_source(grid.axis(k), idx[k] + o, b), at);
}

template <class T, int N>
Point<T, N> point_at(const Grid<N>& grid, const std::array<int, N>& idx) {
  Point<T, N> p{};
  for (int k = 0; k < N; ++k) {
    const double c = grid.coordinate(k, idx[k]);
    p.x[k] = T(c);
    p.sin[k] = T(std::sin(c));
    p.cos[k] = T(std::cos(c));
  }
  return p;
}

// The Godunov flux of axis k from the one-sided derivatives a, b, by its definition (max of H_k
// over [a, b] if a <= b, min over [b, a] otherwise), with H_k(q) = H(x, q e_k), read from the
// system's hamiltonian rather than its rate ranges: for a separable H, H(x, q e_k) is the axis'
// own term (every other term vanishes at p_j = 0), concave and piecewise linear with its kink at
// 0, so the candidates a, b and 0 hold the extremes.
template <class Sys, class T, int N>
T godunov_by_definition(const Sys& sys, const Point<T, N>& x, int k, T a, T b) {
  auto h = [&](T q) {
    std::array<T, N> p{};
    p[k] = q;
    return sys.template hamiltonian<T>(x, p);
  };
  if (a > b) return std::min(h(a), h(b));
  T best = std::max(h(a), h(b));
  if (a < T(0) && T(0) < b) best = std::max(best, h(T(0)));
  return best;
}

// out = F(u) with dissipation coefficients `alpha` (global LF), the system's partial bounds at
// each point (local LF), or the Godunov flux; clamped to min(F, 0) for a tube.
template <class Sys, class T, int N>
void rhs(const Grid<N>& grid, const Sys& sys, SpatialScheme scheme, Dissipation diss,
         Boundary boundary, ReachMode mode, const std::array<T, N>& alpha, std::span<const T> u,
         std::span<T> out) {
  with_scheme(scheme, [&]<class S>() {
    constexpr int g = S::ghost_width;
    for (std::int64_t f = 0; f < grid.size(); ++f) {
      const std::array<int, N> idx = grid.multi_index(f);
      const Point<T, N> x = point_at<T, N>(grid, idx);
      std::array<T, N> dm, dp, p;
      for (int k = 0; k < N; ++k) {
        std::array<T, 2 * g + 1> v{};
        for (int o = -g; o <= g; ++o) v[o + g] = shifted_value<T, N>(grid, u, idx, k, o, boundary);
        std::tie(dm[k], dp[k]) = S::derivatives_at_point(v, T(grid.spacing(k)));
        p[k] = (dm[k] + dp[k]) / 2;
      }
      T r = 0;
      if (diss == Dissipation::Godunov) {
        for (int k = 0; k < N; ++k) r += godunov_by_definition<Sys, T, N>(sys, x, k, dm[k], dp[k]);
      } else {
        const std::array<T, N> a =
            diss == Dissipation::GlobalLF ? alpha : sys.template partial_bounds<T>(x);
        r = sys.template hamiltonian<T>(x, p);
        for (int k = 0; k < N; ++k) r += a[k] * (dp[k] - dm[k]) / 2;
      }
      out[f] = mode == ReachMode::Tube ? std::min(r, T(0)) : r;
    }
  });
}

// One forward-Euler stage u + dt F(u), the unit the fast kernel's throughput is compared on.
template <class Sys, class T, int N>
std::vector<T> euler_stage(const Grid<N>& grid, const Sys& sys, SpatialScheme scheme,
                           Dissipation diss, Boundary boundary, ReachMode mode,
                           const std::array<T, N>& alpha, std::span<const T> u, T dt,
                           bool bounded = false) {
  std::vector<T> out(u.size());
  rhs<Sys, T, N>(grid, sys, scheme, diss, boundary, mode, alpha, u, out);
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    out[f] = u[f] + dt * out[f];
    if (!bounded) continue;
    // Within the range of u at the node and its 2 N axis neighbours, boundary values included.
    const std::array<int, N> idx = grid.multi_index(f);
    T lo = u[f], hi = u[f];
    for (int k = 0; k < N; ++k)
      for (int o : {-1, 1}) {
        const T v = shifted_value<T, N>(grid, u, idx, k, o, boundary);
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    out[f] = std::clamp(out[f], lo, hi);
  }
  return out;
}

}  // namespace hjzones::reference
