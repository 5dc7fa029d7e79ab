// Fifth-order WENO (Jiang & Peng 2000; Osher & Fedkiw 2003, eqs. 3.28-3.39). From the five
// first differences v1..v5 on the upwind side (v_k = (u_{i+k-3} - u_{i+k-4}) / h for Dm; the
// mirror image v1..v5 = d_{i+3}..d_{i-1} for Dp), three third-order ENO candidates
//   p1 = v1/3 - 7 v2/6 + 11 v3/6,  p2 = -v2/6 + 5 v3/6 + v4/3,  p3 = v3/3 + 5 v4/6 - v5/6,
// Jiang-Shu smoothness indicators
//   S1 = 13/12 (v1 - 2 v2 + v3)^2 + 1/4 (v1 - 4 v2 + 3 v3)^2,
//   S2 = 13/12 (v2 - 2 v3 + v4)^2 + 1/4 (v2 - v4)^2,
//   S3 = 13/12 (v3 - 2 v4 + v5)^2 + 1/4 (3 v3 - 4 v4 + v5)^2,
// weights a_k = (0.1, 0.6, 0.3)_k / (S_k + eps)^2 and the result sum a_k p_k / sum a_k.
// eps follows Osher & Fedkiw eq. 3.38, scaled per point: 1e-6 max_k v_k^2 (so the scheme is
// invariant to the scale of V) plus a floor 1e-15 that keeps (S + eps)^2 a normal float32.
#pragma once

#include <algorithm>
#include <array>
#include <string_view>
#include <utility>

#include "hjzones/detail/whole_vectors.hpp"
#include "hjzones/solver_options.hpp"

namespace hjzones::schemes {

struct WENO5 {
  static constexpr SpatialScheme id = SpatialScheme::WENO5;
  static constexpr std::string_view name = "weno5";
  static constexpr int ghost_width = 3;
  // The largest stable CFL number with TVD Runge-Kutta of order 1, 2, 3 (schemes.hpp). Forward
  // Euler blows up at CFL 0.75 already (0: refused); RK2 and RK3 stay bounded to 1.
  static constexpr std::array<double, 3> largest_cfl = {0.0, 1.0, 1.0};

  // The WENO5 approximation from the five first differences v1..v5 (already divided by h).
  // Always inlined: only inlined into the line kernel's loop can it be vectorised (left to the
  // compiler's heuristics it stayed a call per point in some translation units).
  template <class T>
  [[gnu::always_inline]] static T approximation(T v1, T v2, T v3, T v4, T v5) {
    const T p1 = v1 * T(1.0 / 3) - v2 * T(7.0 / 6) + v3 * T(11.0 / 6);
    const T p2 = -v2 * T(1.0 / 6) + v3 * T(5.0 / 6) + v4 * T(1.0 / 3);
    const T p3 = v3 * T(1.0 / 3) + v4 * T(5.0 / 6) - v5 * T(1.0 / 6);
    const T a = v1 - 2 * v2 + v3, b = v1 - 4 * v2 + 3 * v3;
    const T c = v2 - 2 * v3 + v4, d = v2 - v4;
    const T e = v3 - 2 * v4 + v5, f = 3 * v3 - 4 * v4 + v5;
    const T s1 = T(13.0 / 12) * a * a + T(0.25) * b * b;
    const T s2 = T(13.0 / 12) * c * c + T(0.25) * d * d;
    const T s3 = T(13.0 / 12) * e * e + T(0.25) * f * f;
    const T vmax =
        std::max(std::max(std::max(v1 * v1, v2 * v2), std::max(v3 * v3, v4 * v4)), v5 * v5);
    const T eps = T(1e-6) * vmax + T(1e-15);
    const T a1 = T(0.1) / ((s1 + eps) * (s1 + eps));
    const T a2 = T(0.6) / ((s2 + eps) * (s2 + eps));
    const T a3 = T(0.3) / ((s3 + eps) * (s3 + eps));
    return (a1 * p1 + a2 * p2 + a3 * p3) / (a1 + a2 + a3);
  }

  // (Dm, Dp) for a whole line: lines[j][i] = u_{i + j - 3}, j = 0..6 (the layout schemes.hpp
  // explains). Unit-stride, in whole vectors (detail/whole_vectors.hpp).
  template <class T>
  static void derivatives_on_line(const T* const* lines, int n, T inv_h, T* __restrict dm,
                                  T* __restrict dp) {
    const T *um3 = lines[0], *um2 = lines[1], *um1 = lines[2], *u0 = lines[3];
    const T *up1 = lines[4], *up2 = lines[5], *up3 = lines[6];
    detail::for_each_point_in_whole_vectors(
        n, [&](int i) __attribute__((always_inline)) {
          const T d1 = (um2[i] - um3[i]) * inv_h, d2 = (um1[i] - um2[i]) * inv_h;
          const T d3 = (u0[i] - um1[i]) * inv_h, d4 = (up1[i] - u0[i]) * inv_h;
          const T d5 = (up2[i] - up1[i]) * inv_h, d6 = (up3[i] - up2[i]) * inv_h;
          dm[i] = approximation(d1, d2, d3, d4, d5);
          dp[i] = approximation(d6, d5, d4, d3, d2);
        });
  }

  // (Dm, Dp) at one point from v[o + 3] = u_{i+o}, o = -3..3: the plain formula.
  template <class T>
  static std::pair<T, T> derivatives_at_point(const std::array<T, 2 * ghost_width + 1>& v, T h) {
    auto u = [&](int o) { return v[o + ghost_width]; };
    auto d = [&](int o) { return (u(o) - u(o - 1)) / h; };  // difference ending at o
    return {approximation(d(-2), d(-1), d(0), d(1), d(2)),
            approximation(d(3), d(2), d(1), d(0), d(-1))};
  }
};

}  // namespace hjzones::schemes
