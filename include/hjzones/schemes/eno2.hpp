// Second-order ENO (Osher & Fedkiw 2003, eqs. 3.24-3.27): the first difference plus h times the
// smaller-magnitude second divided difference of the two stencils on the upwind side,
//   Q_j = u_{j+1} - 2 u_j + u_{j-1},
//   Dm = (u_i - u_{i-1}) / h + minmod_abs(Q_{i-1}, Q_i) / (2 h),
//   Dp = (u_{i+1} - u_i) / h - minmod_abs(Q_i, Q_{i+1}) / (2 h),
// where minmod_abs(a, b) is the argument of smaller magnitude (b on a tie).
#pragma once

#include <array>
#include <cmath>
#include <string_view>
#include <utility>

#include "hjzones/detail/whole_vectors.hpp"
#include "hjzones/solver_options.hpp"

namespace hjzones::schemes {

struct ENO2 {
  static constexpr SpatialScheme id = SpatialScheme::ENO2;
  static constexpr std::string_view name = "eno2";
  static constexpr int ghost_width = 2;
  // The largest stable CFL number with TVD Runge-Kutta of order 1, 2, 3 (schemes.hpp). Forward
  // Euler amplifies the second-order stencil's smooth modes at any step (0: refused). With RK2,
  // advection blows up from CFL 0.98 on (0.95 stays bounded for 100 periods); 0.9 keeps a
  // margin. The bounded clamp only hides the blow-up: at CFL 1 its error after ten periods is
  // 3.4 times CFL 0.75's. RK3 is stable to 1.
  static constexpr std::array<double, 3> largest_cfl = {0.0, 0.9, 1.0};

  // The argument of smaller magnitude (ENO's choice of the smoother divided difference).
  template <class T>
  static T minmod_abs(T a, T b) {
    return std::abs(a) < std::abs(b) ? a : b;
  }

  // (Dm, Dp) for a whole line: lines[j][i] = u_{i + j - 2}, j = 0..4 (the layout schemes.hpp
  // explains). Unit-stride, in whole vectors (detail/whole_vectors.hpp).
  template <class T>
  static void derivatives_on_line(const T* const* lines, int n, T inv_h, T* __restrict dm,
                                  T* __restrict dp) {
    const T *um2 = lines[0], *um1 = lines[1], *u0 = lines[2], *up1 = lines[3], *up2 = lines[4];
    const T half = T(0.5) * inv_h;
    detail::for_each_point_in_whole_vectors(
        n, [&](int i) __attribute__((always_inline)) {
          const T qm = u0[i] - 2 * um1[i] + um2[i];  // Q_{i-1}
          const T q0 = up1[i] - 2 * u0[i] + um1[i];  // Q_i
          const T qp = up2[i] - 2 * up1[i] + u0[i];  // Q_{i+1}
          dm[i] = (u0[i] - um1[i]) * inv_h + minmod_abs(qm, q0) * half;
          dp[i] = (up1[i] - u0[i]) * inv_h - minmod_abs(q0, qp) * half;
        });
  }

  // (Dm, Dp) at one point from v[o + 2] = u_{i+o}, o = -2..2: the plain formula.
  template <class T>
  static std::pair<T, T> derivatives_at_point(const std::array<T, 2 * ghost_width + 1>& v, T h) {
    auto u = [&](int o) { return v[o + ghost_width]; };
    auto q = [&](int o) { return u(o + 1) - 2 * u(o) + u(o - 1); };
    return {(u(0) - u(-1)) / h + minmod_abs(q(-1), q(0)) / (2 * h),
            (u(1) - u(0)) / h - minmod_abs(q(0), q(1)) / (2 * h)};
  }
};

}  // namespace hjzones::schemes
