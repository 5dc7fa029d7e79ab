#include "hjzones/road.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

namespace hjzones {
namespace {

double segment_heading(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return std::atan2(b[1] - a[1], b[0] - a[0]);
}

// Cumulative arc lengths of a polyline's points.
std::vector<double> arcs(const Polyline& line) {
  std::vector<double> s(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i)
    s[i] = s[i - 1] + std::hypot(line[i][0] - line[i - 1][0], line[i][1] - line[i - 1][1]);
  return s;
}

}  // namespace

double length(const Polyline& line) {
  return arcs(line).back();
}

Polyline centre_line(const Lanelet& lanelet) {
  const Polyline &left = lanelet.left, &right = lanelet.right;
  Polyline centre(left.size());
  for (std::size_t i = 0; i < left.size(); ++i)
    centre[i] = {(left[i][0] + right[i][0]) / 2, (left[i][1] + right[i][1]) / 2};
  return centre;
}

PolylinePoint nearest_point(const Polyline& line, double x, double y) {
  PolylinePoint best{0, line.front()[0], line.front()[1], 0};
  double best_d2 = std::numeric_limits<double>::infinity(), arc = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const auto& a = line[i];
    const auto& b = line[i + 1];
    const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0 ? std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / len2, 0.0, 1.0) : 0;
    const double px = a[0] + t * dx, py = a[1] + t * dy;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 < best_d2 && len2 > 0) {
      best_d2 = d2;
      best = {arc + t * std::sqrt(len2), px, py, std::atan2(dy, dx)};
    }
    arc += std::sqrt(len2);
  }
  return best;
}

PolylinePoint point_at(const Polyline& line, double arc) {
  const std::vector<double> s = arcs(line);
  // The segment holding `arc`: the first or the last one beyond the ends.
  std::size_t i = 0;
  while (i + 2 < line.size() && s[i + 1] < arc) ++i;
  while (i > 0 && s[i + 1] - s[i] <= 0) --i;  // a repeated point has no direction
  const auto& a = line[i];
  const auto& b = line[i + 1];
  const double len = s[i + 1] - s[i];
  const double t = len > 0 ? (arc - s[i]) / len : 0;
  return {arc, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), segment_heading(a, b)};
}

bool contains(const Lanelet& lanelet, double x, double y) {
  Polyline outline = lanelet.left;
  outline.insert(outline.end(), lanelet.right.rbegin(), lanelet.right.rend());
  bool inside = false;  // even-odd rule
  for (std::size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
    const auto& a = outline[i];
    const auto& b = outline[j];
    if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
      inside = !inside;
  }
  return inside;
}

const Lanelet* lane_of(const Scene& scene, const Pose& pose) {
  const Lanelet* best = nullptr;
  double best_turn = std::numeric_limits<double>::infinity();
  for (const Lanelet& l : scene.lanelets) {
    if (!contains(l, pose.x, pose.y)) continue;
    const double turn =
        std::abs(wrap_angle(nearest_point(centre_line(l), pose.x, pose.y).heading - pose.heading));
    if (turn < best_turn) best = &l, best_turn = turn;
  }
  if (best) return best;
  for (const bool aligned_only : {true, false}) {
    double best_d = std::numeric_limits<double>::infinity();
    for (const Lanelet& l : scene.lanelets) {
      const PolylinePoint p = nearest_point(centre_line(l), pose.x, pose.y);
      if (aligned_only && std::abs(wrap_angle(p.heading - pose.heading)) > std::numbers::pi / 2)
        continue;
      const double d = std::hypot(p.x - pose.x, p.y - pose.y);
      if (d < best_d) best = &l, best_d = d;
    }
    if (best) return best;
  }
  return nullptr;
}

std::optional<Frame> lane_frame(const Scene& scene, const Pose& pose) {
  const Lanelet* lane = lane_of(scene, pose);
  if (!lane) return std::nullopt;
  const PolylinePoint p = nearest_point(centre_line(*lane), pose.x, pose.y);
  return Frame{p.x, p.y, p.heading};
}

Polyline lane_path(const Scene& scene, const Lanelet& start, double distance) {
  std::unordered_map<long, const Lanelet*> by_id;
  for (const Lanelet& l : scene.lanelets) by_id[l.id] = &l;
  std::unordered_set<long> taken{start.id};
  Polyline path = centre_line(start);
  const Lanelet* current = &start;
  while (length(path) < distance) {
    const double end_heading = segment_heading(path[path.size() - 2], path.back());
    const Lanelet* next = nullptr;
    double next_turn = std::numeric_limits<double>::infinity();
    for (long id : current->successors) {
      const auto it = by_id.find(id);
      if (it == by_id.end() || taken.count(id)) continue;
      const Polyline c = centre_line(*it->second);
      const double turn = std::abs(wrap_angle(segment_heading(c[0], c[1]) - end_heading));
      if (turn < next_turn) next = it->second, next_turn = turn;
    }
    if (!next) break;
    taken.insert(next->id);
    const Polyline c = centre_line(*next);
    // The successor's first point repeats the lanelet's last one.
    const bool repeats = std::hypot(c[0][0] - path.back()[0], c[0][1] - path.back()[1]) < 1e-6;
    path.insert(path.end(), c.begin() + (repeats ? 1 : 0), c.end());
    current = next;
  }
  return path;
}

}  // namespace hjzones
