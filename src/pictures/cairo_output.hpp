// Writing a Cairo drawing to PNG or SVG, shared by the slice plots and the charts.
#pragma once

#include <cairo.h>

#include <functional>
#include <string>

namespace hjzones::detail {

// Draws width x height (pixels for PNG, points for SVG) with `draw` and writes it to `path` by
// its extension, via a temporary file renamed when complete. Throws std::invalid_argument for
// another extension, std::runtime_error on I/O failure.
void write_cairo_picture(const std::string& path, int width, int height,
                         const std::function<void(cairo_t*)>& draw);

// Round tick step: 1, 2 or 5 times a power of ten, about 6 ticks over the span.
double tick_step(double span);

}  // namespace hjzones::detail
