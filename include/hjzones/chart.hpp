// Line charts with Cairo (benchmark scaling plots): one polyline with markers per series,
// linear or logarithmic axes, a legend.
#pragma once

#include <string>
#include <vector>

namespace hjzones {

struct ChartSeries {
  std::string label;
  std::vector<double> x, y;  // same length; > 0 on a logarithmic axis
};

struct LineChart {
  std::string title, x_label, y_label;
  bool log_x = true, log_y = true;
  std::vector<ChartSeries> series;
  int width = 800, height = 560;  // pixels (PNG) or points (SVG)
};

// Writes PNG or SVG by the extension of `path`, via a temporary file renamed when complete.
// Throws std::invalid_argument for another extension, an empty chart, mismatched x/y lengths
// or a value <= 0 on a logarithmic axis; std::runtime_error on I/O failure.
void write_line_chart(const std::string& path, const LineChart& chart);

}  // namespace hjzones
