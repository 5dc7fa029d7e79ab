#include "cairo_output.hpp"

#include <cairo-svg.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/output_file.hpp"

namespace hjzones::detail {

void write_cairo_picture(const std::string& path, int width, int height,
                         const std::function<void(cairo_t*)>& draw) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".png" && ext != ".svg")
    throw std::invalid_argument(fmt::format("{}: the picture must end in .png or .svg", path));
  check_output_file(path, "picture");  // never renamed onto a directory or a device
  const std::string tmp = path + ".tmp";
  cairo_surface_t* surface = ext == ".png"
                                 ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height)
                                 : cairo_svg_surface_create(tmp.c_str(), width, height);
  cairo_t* cr = cairo_create(surface);
  try {
    draw(cr);
  } catch (...) {  // nothing half-written stays behind, nothing leaks
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
    std::remove(tmp.c_str());
    throw;
  }
  // A drawing error (a non-invertible transform, a NaN coordinate) leaves the picture blank:
  // it fails the write like a surface error.
  cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  if (status == CAIRO_STATUS_SUCCESS && ext == ".png")
    status = cairo_surface_write_to_png(surface, tmp.c_str());
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp.c_str());
    throw std::runtime_error(
        fmt::format("{}: cannot write picture ({})", path, cairo_status_to_string(status)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: cannot rename {} ({})", path, tmp, ec.message()));
  }
}

double tick_step(double span) {
  const double raw = span / 6, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

}  // namespace hjzones::detail
