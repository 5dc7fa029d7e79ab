// A plain, single-threaded, point-by-point evaluation of the Lax-Friedrichs right-hand side
// F(u) and one explicit Euler stage. It gathers each stencil through index arithmetic, with no
// line buffers, no tables and no dispatch tricks: the slow and obvious reference that tests
// compare the fast kernel with, and that benchmarks put next to it.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "hjzones/derivatives.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/system.hpp"

namespace hjzones::reference {

// u at `idx` displaced by `o` nodes along axis k: wrapped on a periodic axis, extrapolated away
// from zero beyond a non-periodic one.
template <class T, int N>
T shifted_value(const Grid<N>& grid, std::span<const T> u, std::array<int, N> idx, int k, int o) {
  const int n = grid.points(k), i = idx[k] + o;
  if (grid.axis(k).periodic) {
    idx[k] = ((i % n) + n) % n;
    return u[grid.flat_index(idx)];
  }
  if (i >= 0 && i < n) {
    idx[k] = i;
    return u[grid.flat_index(idx)];
  }
  const int edge = i < 0 ? 0 : n - 1, inner = i < 0 ? 1 : n - 2;
  idx[k] = edge;
  const T e = u[grid.flat_index(idx)];
  idx[k] = inner;
  const T q = u[grid.flat_index(idx)];
  return detail::extrapolate_away_from_zero(e, q, i < 0 ? -i : i - (n - 1));
}

// (Dm, Dp) at one point along axis k, from the 7-point neighbourhood u_{i-3} .. u_{i+3}.
template <class T>
std::pair<T, T> one_sided(SpatialScheme s, const std::array<T, 7>& v, T h) {
  auto u = [&](int o) { return v[o + 3]; };
  switch (s) {
    case SpatialScheme::Upwind1:
      return {(u(0) - u(-1)) / h, (u(1) - u(0)) / h};
    case SpatialScheme::ENO2: {
      auto q = [&](int o) { return u(o + 1) - 2 * u(o) + u(o - 1); };
      return {(u(0) - u(-1)) / h + detail::minmod_abs(q(-1), q(0)) / (2 * h),
              (u(1) - u(0)) / h - detail::minmod_abs(q(0), q(1)) / (2 * h)};
    }
    default: {
      auto d = [&](int o) { return (u(o) - u(o - 1)) / h; };  // difference ending at o
      return {detail::weno5(d(-2), d(-1), d(0), d(1), d(2)),
              detail::weno5(d(3), d(2), d(1), d(0), d(-1))};
    }
  }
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

// out = F(u) with dissipation coefficients `alpha` (global LF) or the system's partial bounds
// at each point (local LF); clamped to min(F, 0) for a tube.
template <class Sys, class T, int N>
void rhs(const Grid<N>& grid, const Sys& sys, SpatialScheme scheme, Dissipation diss,
         ReachMode mode, const std::array<T, N>& alpha, std::span<const T> u, std::span<T> out) {
  const int g = ghost_width(scheme);
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const std::array<int, N> idx = grid.multi_index(f);
    const Point<T, N> x = point_at<T, N>(grid, idx);
    std::array<T, N> dm, dp, p;
    for (int k = 0; k < N; ++k) {
      std::array<T, 7> v{};
      for (int o = -g; o <= g; ++o) v[o + 3] = shifted_value<T, N>(grid, u, idx, k, o);
      std::tie(dm[k], dp[k]) = one_sided<T>(scheme, v, T(grid.spacing(k)));
      p[k] = (dm[k] + dp[k]) / 2;
    }
    const std::array<T, N> a =
        diss == Dissipation::GlobalLF ? alpha : sys.template partial_bounds<T>(x);
    T r = sys.template hamiltonian<T>(x, p);
    for (int k = 0; k < N; ++k) r += a[k] * (dp[k] - dm[k]) / 2;
    out[f] = mode == ReachMode::Tube ? std::min(r, T(0)) : r;
  }
}

// One forward-Euler stage u + dt F(u), the unit the fast kernel's throughput is compared on.
template <class Sys, class T, int N>
std::vector<T> euler_stage(const Grid<N>& grid, const Sys& sys, SpatialScheme scheme,
                           Dissipation diss, ReachMode mode, const std::array<T, N>& alpha,
                           std::span<const T> u, T dt) {
  std::vector<T> out(u.size());
  rhs<Sys, T, N>(grid, sys, scheme, diss, mode, alpha, u, out);
  for (std::size_t i = 0; i < u.size(); ++i) out[i] = u[i] + dt * out[i];
  return out;
}

}  // namespace hjzones::reference
