#include "hjzones/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "cairo_output.hpp"
#include "hjzones/contour.hpp"

namespace hjzones {
namespace {

using detail::tick_step;

struct Frame {  // data coordinates -> device coordinates
  double left, top, right, bottom;
  double x0, x1, y0, y1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

double axis_end(const Axis& a) {
  return a.periodic ? a.upper : a.coordinate(a.points - 1);
}

std::string axis_label(const Axis& a) {
  return a.unit.empty() ? a.name : fmt::format("{} [{}]", a.name, a.unit);
}

// Bilinear value of the slice at (x, y).
double slice_value(const Slice2D& s, double x, double y) {
  const AxisBracket bx = bracket(s.axis_x, std::clamp(x, s.axis_x.lower, axis_end(s.axis_x)));
  const AxisBracket by = bracket(s.axis_y, std::clamp(y, s.axis_y.lower, axis_end(s.axis_y)));
  auto v = [&](int i, int j) { return s.values[std::size_t(j) * s.nx + i]; };
  return (1 - by.w) * ((1 - bx.w) * v(bx.i0, by.i0) + bx.w * v(bx.i1, by.i0)) +
         by.w * ((1 - bx.w) * v(bx.i0, by.i1) + bx.w * v(bx.i1, by.i1));
}

// The zone as a raster of the plot area, one device pixel per sample of the bilinear slice.
void draw_zone(cairo_t* cr, const Frame& f, const Slice2D& s) {
  const int w = int(f.right - f.left), h = int(f.bottom - f.top);
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  const int stride = cairo_image_surface_get_stride(img);
  unsigned char* data = cairo_image_surface_get_data(img);
  const std::uint32_t inside = 0x8C1C3F77u;  // premultiplied ARGB of (0.20, 0.45, 0.85, 0.55)
  for (int r = 0; r < h; ++r) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(r) * stride);
    const double y = f.y1 - (r + 0.5) / h * (f.y1 - f.y0);
    for (int c = 0; c < w; ++c) {
      const double x = f.x0 + (c + 0.5) / w * (f.x1 - f.x0);
      const bool on_grid = x >= s.axis_x.lower && x <= axis_end(s.axis_x) && y >= s.axis_y.lower &&
                           y <= axis_end(s.axis_y);
      row[c] = on_grid && slice_value(s, x, y) <= 0 ? inside : 0u;
    }
  }
  cairo_surface_mark_dirty(img);
  cairo_set_source_surface(cr, img, f.left, f.top);
  cairo_paint(cr);
  cairo_surface_destroy(img);
}

void draw_contour(cairo_t* cr, const Frame& f, const Slice2D& s, double r, double g, double b,
                  bool dashed) {
  cairo_set_source_rgb(cr, r, g, b);
  cairo_set_line_width(cr, 2.0);
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
  for (const Segment& seg : contour(s)) {
    cairo_move_to(cr, f.px(seg.x0), f.py(seg.y0));
    cairo_line_to(cr, f.px(seg.x1), f.py(seg.y1));
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

void draw_axes(cairo_t* cr, const Frame& f, const SlicePlot& p) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_text_extents_t te;
  auto text = [&](const std::string& t, double x, double y, double ax, double ay) {
    cairo_text_extents(cr, t.c_str(), &te);
    cairo_move_to(cr, x - ax * te.width - te.x_bearing, y - ay * te.height - te.y_bearing);
    cairo_show_text(cr, t.c_str());
  };
  const double sx = tick_step(f.x1 - f.x0), sy = tick_step(f.y1 - f.y0);
  for (double x = std::ceil(f.x0 / sx) * sx; x <= f.x1 + 1e-9 * sx; x += sx) {
    cairo_move_to(cr, f.px(x), f.bottom);
    cairo_line_to(cr, f.px(x), f.bottom + 5);
    cairo_stroke(cr);
    text(fmt::format("{:g}", std::abs(x) < 1e-12 * sx ? 0.0 : x), f.px(x), f.bottom + 8, 0.5, 0);
  }
  for (double y = std::ceil(f.y0 / sy) * sy; y <= f.y1 + 1e-9 * sy; y += sy) {
    cairo_move_to(cr, f.left - 5, f.py(y));
    cairo_line_to(cr, f.left, f.py(y));
    cairo_stroke(cr);
    text(fmt::format("{:g}", std::abs(y) < 1e-12 * sy ? 0.0 : y), f.left - 8, f.py(y), 1, 0.5);
  }
  text(axis_label(p.zone.axis_x), (f.left + f.right) / 2, f.bottom + 28, 0.5, 0);
  cairo_save(cr);
  cairo_translate(cr, f.left - 52, (f.top + f.bottom) / 2);
  cairo_rotate(cr, -M_PI / 2);
  text(axis_label(p.zone.axis_y), 0, 0, 0.5, 0.5);
  cairo_restore(cr);
  cairo_set_font_size(cr, 14);
  text(p.title, (f.left + f.right) / 2, f.top - 14, 0.5, 1);
}

void draw_layer(cairo_t* cr, const Frame& f, const PlotLayer& l) {
  if (l.x.size() != l.y.size())
    throw std::invalid_argument("write_slice_plot: a layer's x and y differ in length");
  cairo_set_source_rgb(cr, l.rgb[0], l.rgb[1], l.rgb[2]);
  if (l.kind == PlotLayer::Kind::Line) {
    cairo_set_line_width(cr, l.size);
    for (std::size_t k = 0; k < l.x.size(); ++k)
      (k ? cairo_line_to : cairo_move_to)(cr, f.px(l.x[k]), f.py(l.y[k]));
    cairo_stroke(cr);
    return;
  }
  for (std::size_t k = 0; k < l.x.size(); ++k) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, f.px(l.x[k]), f.py(l.y[k]), l.size, 0, 2 * M_PI);
  }
  cairo_fill(cr);
}

void draw_legend(cairo_t* cr, const Frame& f, const SlicePlot& p) {
  const double x = f.right - 190, y = f.top + 10;
  std::vector<const PlotLayer*> entries;
  for (const PlotLayer& l : p.layers)
    if (!l.label.empty()) entries.push_back(&l);
  const int rows = (p.baseline ? 2 : 1) + int(entries.size());
  cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
  cairo_rectangle(cr, x, y, 180, 10 + 22 * rows);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 12);
  cairo_set_source_rgba(cr, 0.20, 0.45, 0.85, 0.55);
  cairo_rectangle(cr, x + 8, y + 9, 24, 12);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, x + 40, y + 20);
  cairo_show_text(cr, p.zone_label.c_str());
  if (p.baseline) {
    const double dash[] = {6.0, 4.0};
    cairo_set_source_rgb(cr, 0.85, 0.40, 0.05);
    cairo_set_line_width(cr, 2);
    cairo_set_dash(cr, dash, 2, 0);
    cairo_move_to(cr, x + 8, y + 37);
    cairo_line_to(cr, x + 32, y + 37);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x + 40, y + 42);
    cairo_show_text(cr, p.baseline_label.c_str());
  }
  double row = y + 15 + 22 * (p.baseline ? 2 : 1);
  for (const PlotLayer* l : entries) {
    cairo_set_source_rgb(cr, l->rgb[0], l->rgb[1], l->rgb[2]);
    if (l->kind == PlotLayer::Kind::Line) {
      cairo_set_line_width(cr, std::max(2.0, l->size));
      cairo_move_to(cr, x + 8, row);
      cairo_line_to(cr, x + 32, row);
      cairo_stroke(cr);
    } else {
      cairo_arc(cr, x + 20, row, std::max(3.0, l->size), 0, 2 * M_PI);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x + 40, row + 5);
    cairo_show_text(cr, l->label.c_str());
    row += 22;
  }
}

void draw(cairo_t* cr, const SlicePlot& p) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const Axis &ax = p.zone.axis_x, &ay = p.zone.axis_y;
  const std::array<double, 4> w =
      p.window ? *p.window : std::array<double, 4>{ax.lower, axis_end(ax), ay.lower, axis_end(ay)};
  if (!(w[0] < w[1] && w[2] < w[3]))
    throw std::invalid_argument("write_slice_plot: the window must have x0 < x1 and y0 < y1");
  const Frame f{80, 40, double(p.width) - 20, double(p.height) - 60, w[0], w[1], w[2], w[3]};
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_clip(cr);
  draw_zone(cr, f, p.zone);
  draw_contour(cr, f, p.zone, 0.05, 0.20, 0.55, false);
  if (p.baseline) draw_contour(cr, f, *p.baseline, 0.85, 0.40, 0.05, true);
  for (const PlotLayer& l : p.layers) draw_layer(cr, f, l);
  cairo_restore(cr);
  draw_axes(cr, f, p);
  draw_legend(cr, f, p);
}

}  // namespace

void write_slice_plot(const std::string& path, const SlicePlot& plot) {
  detail::write_cairo_picture(path, plot.width, plot.height, [&](cairo_t* cr) { draw(cr, plot); });
}

}  // namespace hjzones
