#include "hjzones/chart.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "cairo_output.hpp"

namespace hjzones {
namespace {

// One axis: data -> [0, 1], linear or in log10.
struct Scale {
  bool log;
  double lo, hi;  // in transformed units
  double t(double v) const { return log ? std::log10(v) : v; }
  double unit(double v) const { return (t(v) - lo) / (hi - lo); }
};

Scale make_scale(const LineChart& c, bool x_axis) {
  const bool log = x_axis ? c.log_x : c.log_y;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const ChartSeries& s : c.series)
    for (double v : x_axis ? s.x : s.y) {
      if (log && !(v > 0))
        throw std::invalid_argument(
            fmt::format("chart '{}': series '{}' has {} <= 0 on a "
                        "logarithmic axis",
                        c.title, s.label, v));
      const double t = log ? std::log10(v) : v;
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
  const double pad = hi > lo ? 0.05 * (hi - lo) : 0.5;
  return {log, lo - pad, hi + pad};
}

// Tick values: 1, 2, 5 x 10^k on a logarithmic axis, round steps on a linear one.
std::vector<double> ticks(const Scale& s) {
  std::vector<double> out;
  if (!s.log) {
    const double step = detail::tick_step(s.hi - s.lo);
    for (double v = std::ceil(s.lo / step) * step; v <= s.hi; v += step) out.push_back(v);
    return out;
  }
  for (int e = int(std::floor(s.lo)); e <= int(std::ceil(s.hi)); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (std::log10(v) >= s.lo && std::log10(v) <= s.hi) out.push_back(v);
    }
  return out;
}

void draw_chart(cairo_t* cr, const LineChart& c, const Scale& sx, const Scale& sy) {
  const double left = 90, top = 40, right = c.width - 20.0, bottom = c.height - 60.0;
  auto px = [&](double x) { return left + sx.unit(x) * (right - left); };
  auto py = [&](double y) { return bottom - sy.unit(y) * (bottom - top); };
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_set_line_width(cr, 1);
  for (double v : ticks(sx)) {  // grid lines and labels
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, px(v), top), cairo_line_to(cr, px(v), bottom), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, px(v) - 12, bottom + 16), cairo_show_text(cr, fmt::format("{:g}", v).c_str());
  }
  for (double v : ticks(sy)) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, py(v)), cairo_line_to(cr, right, py(v)), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left - 50, py(v) + 4), cairo_show_text(cr, fmt::format("{:g}", v).c_str());
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, right - left, bottom - top), cairo_stroke(cr);
  cairo_move_to(cr, (left + right) / 2 - 80, bottom + 40), cairo_show_text(cr, c.x_label.c_str());
  cairo_save(cr);
  cairo_move_to(cr, 20, (top + bottom) / 2 + 80);
  cairo_rotate(cr, -std::numbers::pi / 2);
  cairo_show_text(cr, c.y_label.c_str());
  cairo_restore(cr);
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, left, top - 14), cairo_show_text(cr, c.title.c_str());
  cairo_set_font_size(cr, 12);

  static const double colours[][3] = {{0.12, 0.40, 0.75}, {0.85, 0.40, 0.05}, {0.15, 0.60, 0.25},
                                      {0.70, 0.15, 0.20}, {0.45, 0.30, 0.65}, {0.40, 0.40, 0.40}};
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const ChartSeries& s = c.series[k];
    const double* rgb = colours[k % 6];
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
    cairo_set_line_width(cr, 2);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      (i ? cairo_line_to : cairo_move_to)(cr, px(s.x[i]), py(s.y[i]));
    cairo_stroke(cr);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      cairo_arc(cr, px(s.x[i]), py(s.y[i]), 3.5, 0, 2 * std::numbers::pi);
      cairo_fill(cr);
    }
    const double ly = top + 18 + 18 * double(k);
    cairo_move_to(cr, left + 12, ly), cairo_line_to(cr, left + 36, ly), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left + 42, ly + 4), cairo_show_text(cr, s.label.c_str());
  }
}

}  // namespace

void write_line_chart(const std::string& path, const LineChart& chart) {
  if (chart.series.empty())
    throw std::invalid_argument(fmt::format("chart '{}': no series", chart.title));
  for (const ChartSeries& s : chart.series)
    if (s.x.size() != s.y.size() || s.x.empty())
      throw std::invalid_argument(fmt::format("chart '{}': series '{}' has {} x and {} y values",
                                              chart.title, s.label, s.x.size(), s.y.size()));
  // Bad values throw here, before any file is touched.
  const Scale sx = make_scale(chart, true), sy = make_scale(chart, false);
  detail::write_cairo_picture(path, chart.width, chart.height,
                              [&](cairo_t* cr) { draw_chart(cr, chart, sx, sy); });
}

}  // namespace hjzones
