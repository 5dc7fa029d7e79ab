// The boundary policy, shared by the solver's stage kernel and the reference solver: where the
// value at node i of an axis comes from when i lies beyond the grid. A periodic axis wraps. Beyond
// a non-periodic face (docs/numerics.md, "Boundaries"):
// * Boundary::Extrapolate: the value is extrapolated away from zero from the edge node and its
//   inner neighbour, u_ghost(k) = u_edge + k |u_edge - u_inner| sign(u_edge) (sign(0) = +1): a
//   positive (outside) value grows outward and a negative one falls, so the boundary never pulls
//   a value through zero (the reachability toolboxes' choice). Where values flow in through a
//   face this is a source: a negative edge drags its ghost down, the ghost the edge, and at a box
//   corner of two inflow faces the two feed each other step after step (the lane change demo's
//   baseline fell to -40,814 m there, far below its target's minimum).
// * Boundary::Constant: u_ghost(k) = u_edge. No value enters through the face: the one-sided
//   difference across it is 0, so the upwind flux uses only the rates that point inward, as if
//   the state slid along the face (the speed axes' saturation, applied to every face). Every
//   ghost is a value of the grid, so a monotone scheme keeps the values within the range of its
//   data (a maximum principle), and the value of paths that stay in the box is not raised: the
//   sliding paths include every path that stays inside.
#pragma once

#include <cmath>
#include <string_view>

#include "hjzones/grid.hpp"

namespace hjzones {

enum class Boundary { Extrapolate, Constant };

inline constexpr std::string_view boundary_names = "extrapolate|constant";
std::string_view to_string(Boundary b);
// The spellings of boundary_names; throws std::invalid_argument listing them.
Boundary parse_boundary(std::string_view s);

// The value at node i of an axis: u[node] if dist == 0, else the extrapolated ghost dist nodes
// beyond the edge node `node`, whose inner neighbour is `inner`.
struct BoundarySource {
  int node = 0, inner = 0, dist = 0;
};

inline BoundarySource boundary_source(const Axis& axis, int i, Boundary b) {
  const int n = axis.points;
  if (axis.periodic) return {((i % n) + n) % n, 0, 0};
  if (i >= 0 && i < n) return {i, 0, 0};
  const int edge = i < 0 ? 0 : n - 1;
  if (b == Boundary::Constant) return {edge, 0, 0};
  return {edge, i < 0 ? 1 : n - 2, i < 0 ? -i : i - (n - 1)};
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
