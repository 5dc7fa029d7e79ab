// The reference multilinear interpolation of a value array on a runtime-rank grid (value-file
// layout): a plain sum over the 2^N corners, with a per-axis bracket. Zone (zone.hpp) is the one
// interpolator that readers use (queries, scenes, verification, slices for pictures); this is its
// slow oracle in the tests, and `bracket` the cell of a picture's pixel on a 2D slice.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hjzones/grid.hpp"

namespace hjzones {

// The two neighbouring nodes of coordinate x on one axis and the weight of the upper one:
// value = (1 - w) u[i0] + w u[i1]. A periodic axis wraps x within max_periodic_wraps periods
// (grid.hpp); on a non-periodic axis x must lie in [lower, upper]; else, and for a non-finite x,
// std::out_of_range naming the axis and its range.
struct AxisBracket {
  int i0 = 0, i1 = 0;
  double w = 0;
};
AxisBracket bracket(const Axis& axis, double x);

// Multilinear interpolation at x (one coordinate per axis), 2^N corner reads.
double interpolate(const std::vector<Axis>& axes, std::span<const float> values,
                   std::span<const double> x);

// A 2D slice: values[j * nx + i] at (x = axis_x.coordinate(i), y = axis_y.coordinate(j)).
struct Slice2D {
  Axis axis_x, axis_y;
  int nx = 0, ny = 0;
  std::vector<double> values;
};

}  // namespace hjzones
