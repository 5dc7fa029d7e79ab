// One-sided spatial derivatives along one axis, computed for a whole grid line at once.
//
// `lines[j]` points to the values of the line displaced by (j - g) nodes along the axis being
// differentiated, j = 0..2g, g = ghost_width(S): lines[j][i] = u_{i + j - g}. The same kernel
// serves the contiguous axis (lines[j] = extended_line + j) and the slow axes (neighbouring lines),
// so the inner loop over i is unit-stride and vectorisable. Formulas: Osher & Fedkiw (2003)
// eqs. 3.24-3.27 (ENO2) and 3.28-3.39 (WENO5, Jiang & Peng 2000); docs/solver.md lists the
// schemes.
#pragma once

#include <algorithm>
#include <cmath>

#include "hjzones/solver_options.hpp"

namespace hjzones::detail {

// The argument of smaller magnitude (ENO's choice of the smoother divided difference).
template <class T>
inline T minmod_abs(T a, T b) {
  return std::abs(a) < std::abs(b) ? a : b;
}

// WENO5 approximation from the five first differences v1..v5 (already divided by h).
// eps follows Osher & Fedkiw eq. 3.38, scaled per point: 1e-6 max_k v_k^2 plus a floor that
// keeps (S + eps)^2 a normal number in float32.
template <class T>
inline T weno5(T v1, T v2, T v3, T v4, T v5) {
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

template <SpatialScheme S, class T>
inline void one_sided_derivatives(const T* const* lines, int n, T inv_h, T* __restrict dm,
                                  T* __restrict dp) {
  if constexpr (S == SpatialScheme::Upwind1) {
    const T *um = lines[0], *u0 = lines[1], *up = lines[2];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      dm[i] = (u0[i] - um[i]) * inv_h;
      dp[i] = (up[i] - u0[i]) * inv_h;
    }
  } else if constexpr (S == SpatialScheme::ENO2) {
    const T *um2 = lines[0], *um1 = lines[1], *u0 = lines[2], *up1 = lines[3], *up2 = lines[4];
    const T half = T(0.5) * inv_h;
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      const T qm = u0[i] - 2 * um1[i] + um2[i];  // Q_{i-1}
      const T q0 = up1[i] - 2 * u0[i] + um1[i];  // Q_i
      const T qp = up2[i] - 2 * up1[i] + u0[i];  // Q_{i+1}
      dm[i] = (u0[i] - um1[i]) * inv_h + minmod_abs(qm, q0) * half;
      dp[i] = (up1[i] - u0[i]) * inv_h - minmod_abs(q0, qp) * half;
    }
  } else {
    const T *um3 = lines[0], *um2 = lines[1], *um1 = lines[2], *u0 = lines[3];
    const T *up1 = lines[4], *up2 = lines[5], *up3 = lines[6];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      const T d1 = (um2[i] - um3[i]) * inv_h, d2 = (um1[i] - um2[i]) * inv_h;
      const T d3 = (u0[i] - um1[i]) * inv_h, d4 = (up1[i] - u0[i]) * inv_h;
      const T d5 = (up2[i] - up1[i]) * inv_h, d6 = (up3[i] - up2[i]) * inv_h;
      dm[i] = weno5(d1, d2, d3, d4, d5);
      dp[i] = weno5(d6, d5, d4, d3, d2);
    }
  }
}

// Ghost value k >= 1 nodes beyond a non-periodic boundary node `edge` whose inner neighbour is
// `inner`: extrapolation away from zero (numerics.md, "Boundaries"), so a positive (outside)
// value grows outward and the boundary never creates a false zone. sign(0) is taken as +1.
template <class T>
inline T extrapolate_away_from_zero(T edge, T inner, int k) {
  const T step = std::abs(edge - inner);
  return edge + T(k) * (edge < T(0) ? -step : step);
}

}  // namespace hjzones::detail
