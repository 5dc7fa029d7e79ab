// Pictures of 2D slices of zones with Cairo: the zone filled, the baseline outlined, axes with
// units, a legend (like the paper's Fig. 1).
#pragma once

#include <optional>
#include <string>

#include "hjzones/interpolate.hpp"

namespace hjzones {

struct SlicePlot {
  std::string title;
  Slice2D zone;                     // filled where value <= 0
  std::optional<Slice2D> baseline;  // outlined at value = 0
  std::string zone_label = "zone (V <= 0)";
  std::string baseline_label = "baseline zone";
  int width = 800, height = 640;  // pixels (PNG) or points (SVG)
};

// Writes PNG or SVG by the extension of `path`, via a temporary file renamed when complete.
// Throws std::invalid_argument for another extension, std::runtime_error on I/O failure.
void write_slice_plot(const std::string& path, const SlicePlot& plot);

}  // namespace hjzones
