// The top view of a scene step: world coordinates mapped to the picture with y up, at one scale
// on both axes, around the zone's box of relative positions.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/road.hpp"
#include "hjzones/scene.hpp"
#include "pictures/cairo_output.hpp"

namespace hjzones {
namespace {

constexpr int picture_width = 1000, picture_height = 700, legend_height = 60;

struct Rgb {
  double r, g, b;
};
Rgb colour_of(SceneClass c) {
  switch (c) {
    case SceneClass::Zone:
      return {0.84, 0.15, 0.16};  // red
    case SceneClass::BaselineOnly:
      return {1.00, 0.55, 0.05};  // orange
    case SceneClass::Neither:
      return {0.17, 0.63, 0.17};  // green
    case SceneClass::OffGrid:
      return {0.62, 0.62, 0.62};  // grey
  }
  throw std::invalid_argument("unknown SceneClass");
}

// The zone's box of the object's position relative to the frame at the ego, as four corners in
// the frame's (along, left) coordinates: x_R with y_C (lane frame: the lateral position is the
// object's own) or with y_R (the turn: relative to the ego).
std::array<std::array<double, 2>, 4> box_corners(const Zone& zone, const Frame& frame,
                                                 const Pose& ego) {
  const std::vector<std::string> names = zone.axis_names();
  auto axis = [&](std::string_view name) -> const Axis& {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return zone.axes()[k];
    throw std::invalid_argument(fmt::format("zone has no axis {}", name));
  };
  const bool lane = frame_reference(zone.scenario().maneuver) == FrameReference::EgoLane;
  const Axis& along = axis("x_R");
  const Axis& left = axis(lane ? "y_C" : "y_R");
  const std::array<double, 2> e = to_frame(frame, ego.x, ego.y);
  const double a0 = e[0] + along.lower, a1 = e[0] + along.upper;
  const double l0 = lane ? left.lower : e[1] + left.lower,
               l1 = lane ? left.upper : e[1] + left.upper;
  return {{{a0, l0}, {a1, l0}, {a1, l1}, {a0, l1}}};
}

// A vehicle's outline: a rectangle of length x width centred at the pose, along its heading.
void vehicle_path(cairo_t* cr, const Pose& p, double length, double width) {
  cairo_save(cr);
  cairo_translate(cr, p.x, p.y);
  cairo_rotate(cr, p.heading);
  cairo_rectangle(cr, -length / 2, -width / 2, length, width);
  cairo_restore(cr);
}

}  // namespace

void check_scene_view(double view, std::string_view what) {
  if (!(view == 0 || (view >= 0.5 && view <= 1e5)))
    throw std::invalid_argument(fmt::format(
        "{} = {} must be 0 (the zone's box) or a half-width in [0.5, 100000] m", what, view));
}

void draw_scene_step(const std::string& path, const Zone& zone, const Scene& scene,
                     const SceneEgo& ego, const std::vector<SceneRow>& rows, int step,
                     double view) {
  check_scene_view(view, "view");
  const int k = step - ego.first_step;
  if (k < 0 || k >= int(ego.poses.size()))
    throw std::invalid_argument(
        fmt::format("{}: step {}: the ego is not on record then "
                    "(steps {} to {})",
                    scene.path, step, ego.first_step, ego.first_step + int(ego.poses.size()) - 1));
  const Pose& e = ego.poses[std::size_t(k)];
  std::vector<const SceneRow*> at_step;
  for (const SceneRow& r : rows)
    if (r.step == step) at_step.push_back(&r);
  const Frame frame = at_step.empty() ? Frame{e.x, e.y, e.heading} : at_step.front()->reference;

  // The window: the box's corners in the world, padded.
  std::array<std::array<double, 2>, 4> corners = box_corners(zone, frame, e);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (auto& c : corners) {
    c = from_frame(frame, c[0], c[1]);
    x0 = std::min(x0, c[0]), x1 = std::max(x1, c[0]), y0 = std::min(y0, c[1]),
    y1 = std::max(y1, c[1]);
  }
  const double pad = 0.08 * std::max(x1 - x0, y1 - y0);
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  if (view > 0) x0 = e.x - view, x1 = e.x + view, y0 = e.y - view, y1 = e.y + view;
  const int plot_height = picture_height - legend_height;
  const double scale = std::min(picture_width / (x1 - x0), plot_height / (y1 - y0));
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;

  detail::write_cairo_picture(path, picture_width, picture_height, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_save(cr);
    cairo_rectangle(cr, 0, 0, picture_width, plot_height);
    cairo_clip(cr);
    // World to picture: y up, one scale.
    cairo_translate(cr, picture_width / 2.0, plot_height / 2.0);
    cairo_scale(cr, scale, -scale);
    cairo_translate(cr, -cx, -cy);
    const double pixel = 1 / scale;

    for (const Lanelet& l : scene.lanelets) {
      cairo_new_path(cr);
      for (const auto& p : l.left) cairo_line_to(cr, p[0], p[1]);
      for (auto it = l.right.rbegin(); it != l.right.rend(); ++it)
        cairo_line_to(cr, (*it)[0], (*it)[1]);
      cairo_close_path(cr);
      cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
      cairo_set_line_width(cr, pixel);
      cairo_stroke(cr);
    }

    cairo_new_path(cr);
    for (const auto& c : corners) cairo_line_to(cr, c[0], c[1]);
    cairo_close_path(cr);
    const double dash[] = {6 * pixel, 4 * pixel};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.5 * pixel);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);

    auto draw_vehicle = [&](const Pose& p, double length, double width, Rgb c) {
      vehicle_path(cr, p, length, width);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_set_line_width(cr, pixel);
      cairo_stroke(cr);
    };
    for (const SceneRow* r : at_step) {
      const SceneObstacle& o = *scene.obstacle(r->object);
      draw_vehicle(r->object_pose, o.length, o.width, colour_of(r->kind));
    }
    draw_vehicle(e, ego.length, ego.width, {0.12, 0.47, 0.71});
    cairo_restore(cr);

    // Object ids next to the objects, in picture coordinates.
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 11);
    cairo_set_source_rgb(cr, 0, 0, 0);
    for (const SceneRow* r : at_step) {
      const double px = picture_width / 2.0 + (r->object_pose.x - cx) * scale;
      const double py = plot_height / 2.0 - (r->object_pose.y - cy) * scale;
      if (px < 0 || px > picture_width || py < 0 || py > plot_height) continue;
      cairo_move_to(cr, px + 6, py - 6);
      cairo_show_text(cr, std::to_string(r->object).c_str());
    }

    // Title and legend.
    cairo_set_font_size(cr, 14);
    cairo_move_to(cr, 10, 20);
    const std::string title = fmt::format(
        "{}  step {} (t = {:.1f} s)  {} zone; dashed: its box of relative positions",
        scene.benchmark_id, step, step * scene.time_step, maneuver_title(zone.scenario().maneuver));
    cairo_show_text(cr, title.c_str());
    const std::array<SceneClass, 4> classes = {SceneClass::Zone, SceneClass::BaselineOnly,
                                               SceneClass::Neither, SceneClass::OffGrid};
    double x = 10;
    const double y = plot_height + 35;
    auto legend = [&](Rgb c, const std::string& text) {
      cairo_rectangle(cr, x, y - 11, 22, 12);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_move_to(cr, x + 28, y);
      cairo_show_text(cr, text.c_str());
      cairo_text_extents_t ext;
      cairo_text_extents(cr, text.c_str(), &ext);
      x += 28 + ext.x_advance + 24;
    };
    legend({0.12, 0.47, 0.71}, "ego");
    for (SceneClass c : classes) {
      const auto n = std::count_if(at_step.begin(), at_step.end(),
                                   [&](const SceneRow* r) { return r->kind == c; });
      legend(colour_of(c), fmt::format("{} ({})", to_string(c), n));
    }
  });
}

}  // namespace hjzones
