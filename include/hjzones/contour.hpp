// Zero level set of a 2D slice as line segments (marching squares).
#pragma once

#include <vector>

#include "hjzones/interpolate.hpp"

namespace hjzones {

struct Segment {
  double x0, y0, x1, y1;  // in the slice's coordinates
};

// Segments of {v = level} with linear interpolation along cell edges; a saddle cell is
// resolved by the value at its centre (the mean of its corners).
std::vector<Segment> contour(const Slice2D& slice, double level = 0.0);

}  // namespace hjzones
