// The Godunov numerical Hamiltonian of a separable system, axis by axis, with no dissipation term.
//
// Where every player minimises and each axis' rate f_i(x, u) ranges over [lo_i(x), hi_i(x)]
// independently of the other axes (systems declare these ranges; system.hpp), the Hamiltonian
// of dV/ds = H(x, grad V) in time-to-go is a sum of one-dimensional concave terms
//   H(x, p) = sum_i H_i(p_i),  H_i(p) = min(lo_i p, hi_i p),
// piecewise linear with H_i(0) = 0 and its only kink at p = 0. For such H the exact upwind flux
// of each axis, from the one-sided derivatives a = D-_i, b = D+_i, is Godunov's
//   F_i(a, b) = max_{p in [a, b]} H_i(p)  if a <= b,   min_{p in [b, a]} H_i(p)  if a > b
// (Bardi & Osher 1991, SIAM J. Math. Anal. 22; Osher & Shu 1991, SIAM J. Numer. Anal. 28, eq.
// 2.9, in the sign convention of V_s = +H). A concave H_i takes its maximum over [a, b] at a, at
// b or at its kink 0, and its minimum at an end. A drift axis (lo = hi = c) reduces to upwinding,
// c b for c > 0 and c a for c < 0. With first-order differences the scheme is monotone; no
// Lax-Friedrichs term smooths the value, so thin sub-zero sets keep their extent.
#pragma once

#include <algorithm>
#include <limits>

#include "hjzones/system.hpp"

namespace hjzones {

// F_i(a, b) above, branch-free (selects), so that the solver's per-point loop vectorises.
template <class T>
inline T godunov_flux(RateRange<T> r, T a, T b) {
  const T ha = std::min(r.lo * a, r.hi * a), hb = std::min(r.lo * b, r.hi * b);
  const T kink = a <= T(0) && b >= T(0) ? T(0) : std::numeric_limits<T>::lowest();
  const T largest = std::max(std::max(ha, hb), kink);
  const T smallest = std::min(ha, hb);
  return a <= b ? largest : smallest;
}

// The flux of axis K of `System`: upwinding where the system declares the axis a drift axis
// (lo == hi = c: F = c b for c > 0, c a otherwise, what godunov_flux gives there), else
// godunov_flux. The product goes through the same min as in godunov_flux, which keeps the
// compiler from fusing it into the caller's sum (an FMA would round differently, and the
// results must not depend on which path computed them).
template <class System, int K, class T>
inline T axis_flux(RateRange<T> r, T a, T b) {
  if constexpr (requires { System::drift_axes; }) {
    if constexpr (System::drift_axes[std::size_t(K)]) {
      const T x = r.lo > T(0) ? b : a;
      return std::min(r.lo * x, r.hi * x);
    }
  }
  return godunov_flux(r, a, b);
}

}  // namespace hjzones
