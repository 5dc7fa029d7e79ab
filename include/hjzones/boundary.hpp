// The boundary policy, shared by the solver's stage kernel and the reference solver: where the
// value at node i of an axis comes from when i lies beyond the grid. A periodic axis wraps. Beyond
// a non-periodic face the value is extrapolated away from zero from the edge node and its inner
// neighbour, u_ghost(k) = u_edge + k |u_edge - u_inner| sign(u_edge) (sign(0) = +1): a positive
// (outside) value grows outward and a negative one falls, so the boundary never pulls a value
// through zero and never creates a false zone (docs/numerics.md, "Boundaries").
#pragma once

#include <cmath>

#include "hjzones/grid.hpp"

namespace hjzones {

// The value at node i of an axis: u[node] if dist == 0, else the ghost dist nodes beyond the
// edge node `node`, whose inner neighbour is `inner`.
struct BoundarySource {
  int node = 0, inner = 0, dist = 0;
};

inline BoundarySource boundary_source(const Axis& axis, int i) {
  const int n = axis.points;
  if (axis.periodic) return {((i % n) + n) % n, 0, 0};
  if (i >= 0 && i < n) return {i, 0, 0};
  return {i < 0 ? 0 : n - 1, i < 0 ? 1 : n - 2, i < 0 ? -i : i - (n - 1)};
}

// Ghost value k >= 1 nodes beyond the edge node `edge` whose inner neighbour is `inner`.
template <class T>
inline T extrapolate_away_from_zero(T edge, T inner, int k) {
  const T step = std::abs(edge - inner);
  return edge + T(k) * (edge < T(0) ? -step : step);
}

// The value at `src` of an axis whose node j holds at(j).
template <class T, class At>
inline T boundary_value(const BoundarySource& src, At&& at) {
  return src.dist == 0 ? at(src.node)
                       : extrapolate_away_from_zero(at(src.node), at(src.inner), src.dist);
}

}  // namespace hjzones
