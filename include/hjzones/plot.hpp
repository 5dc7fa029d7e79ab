// Pictures of 2D slices of zones with Cairo: the zone filled, the baseline outlined, paths and
// markers over them (verification pictures), axes with units, a legend (like the paper's
// Figs. 1 and 3).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hjzones/interpolate.hpp"

namespace hjzones {

// Drawn over the slice in its coordinates: one polyline, or one marker per point.
struct PlotLayer {
  enum class Kind { Line, Points };
  Kind kind = Kind::Line;
  std::vector<double> x, y;  // same length
  std::array<double, 3> rgb{0, 0, 0};
  double size = 1.5;  // line width or marker radius (pixels)
  std::string label;  // its legend entry; empty: none
};

struct SlicePlot {
  std::string title;
  Slice2D zone;                     // filled where value <= 0
  std::optional<Slice2D> baseline;  // outlined at value = 0
  std::string zone_label = "zone (V <= 0)";
  std::string baseline_label = "baseline zone";
  std::vector<PlotLayer> layers;                // in drawing order
  std::optional<std::array<double, 4>> window;  // x0, x1, y0, y1 shown; default: the slice's
  int width = 800, height = 640;                // pixels (PNG) or points (SVG)
};

// Writes PNG or SVG by the extension of `path`, via a temporary file renamed when complete.
// Throws std::invalid_argument for another extension, std::runtime_error on I/O failure.
void write_slice_plot(const std::string& path, const SlicePlot& plot);

}  // namespace hjzones
