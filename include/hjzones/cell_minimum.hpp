// Sound sampling of a value on a coarse grid from a finer one: each coarse node takes the
// minimum of the fine values over its cell, so that a coarse node counts as inside a sub-zero
// set if some fine node of its cell is. The zones lift the ego's maneuver value this way: the
// feasible set of (psi_E, v_E) is a thin wedge that a joint grid sampled only at its own nodes
// loses (docs/results.md).
//
// The fine grid divides every interval of the coarse one into r: a non-periodic axis of n
// nodes has (n - 1) r + 1 fine nodes (coarse node i is fine node i r), a periodic one n r. The
// cell of coarse node i is the closed box of half a coarse spacing around it on every axis,
// fine nodes i r - floor(r/2) .. i r + floor(r/2), cut at a non-periodic axis' ends and wrapped
// on a periodic one.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "hjzones/grid.hpp"

namespace hjzones {

// The axes refined by r: the same bounds, each interval divided into r.
inline std::vector<Axis> refined_axes(std::vector<Axis> axes, int r) {
  if (r < 1) throw std::invalid_argument("refined_axes: refinement must be >= 1");
  for (Axis& a : axes) a.points = a.periodic ? a.points * r : (a.points - 1) * r + 1;
  return axes;
}

// out[c] = min of fine_values over the cell of coarse node c; fine is coarse refined by r.
template <int N>
void cell_minimum(const Grid<N>& coarse, const Grid<N>& fine, int r,
                  std::span<const float> fine_values, std::span<float> out) {
  const int half = r / 2;
  for (std::int64_t c = 0; c < coarse.size(); ++c) {
    const std::array<int, N> ci = coarse.multi_index(c);
    float m = std::numeric_limits<float>::infinity();
    std::array<int, N> o;
    o.fill(-half);
    while (true) {  // every offset o in [-half, half]^N, like an odometer
      std::array<int, N> fi;
      bool inside = true;
      for (int k = 0; k < N; ++k) {
        const int n = fine.points(k);
        fi[k] = ci[k] * r + o[k];
        if (fine.axis(k).periodic)
          fi[k] = (fi[k] % n + n) % n;
        else
          inside = inside && fi[k] >= 0 && fi[k] < n;
      }
      if (inside) m = std::min(m, fine_values[fine.flat_index(fi)]);
      int k = N - 1;
      while (k >= 0 && ++o[k] > half) o[k--] = -half;
      if (k < 0) break;
    }
    out[c] = m;
  }
}

}  // namespace hjzones
