// First-order one-sided differences (Osher & Fedkiw 2003, ch. 3):
//   Dm = (u_i - u_{i-1}) / h,   Dp = (u_{i+1} - u_i) / h.
// Monotone with RK1 at CFL <= 1: the orderings the tests check exactly hold for it.
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "hjzones/solver_options.hpp"

namespace hjzones::schemes {

struct Upwind1 {
  static constexpr SpatialScheme id = SpatialScheme::Upwind1;
  static constexpr std::string_view name = "upwind1";
  static constexpr int ghost_width = 1;
  // The largest stable CFL number with TVD Runge-Kutta of order 1, 2, 3 (schemes.hpp): monotone
  // with RK1 up to 1, and the higher orders are convex combinations of its stages.
  static constexpr std::array<double, 3> largest_cfl = {1.0, 1.0, 1.0};

  // (Dm, Dp) for a whole line: lines[j][i] = u_{i + j - 1}, j = 0..2 (the layout schemes.hpp
  // explains). Unit-stride and vectorised.
  template <class T>
  static void derivatives_on_line(const T* const* lines, int n, T inv_h, T* __restrict dm,
                                  T* __restrict dp) {
    const T *um = lines[0], *u0 = lines[1], *up = lines[2];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      dm[i] = (u0[i] - um[i]) * inv_h;
      dp[i] = (up[i] - u0[i]) * inv_h;
    }
  }

  // (Dm, Dp) at one point from v[o + 1] = u_{i+o}, o = -1..1: the plain formula.
  template <class T>
  static std::pair<T, T> derivatives_at_point(const std::array<T, 2 * ghost_width + 1>& v, T h) {
    auto u = [&](int o) { return v[o + ghost_width]; };
    return {(u(0) - u(-1)) / h, (u(1) - u(0)) / h};
  }
};

}  // namespace hjzones::schemes
