// Road geometry on a scene's lanelets: centre lines, the lane a pose drives in, the lane frame
// the lane-frame maneuvers measure in (and the frame of every maneuver), and a path that follows
// the lanes.
#pragma once

#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "hjzones/commonroad.hpp"
#include "hjzones/geometry.hpp"
#include "hjzones/maneuvers.hpp"

namespace hjzones {

// The centre line of a lanelet: the midpoints of its bounds' paired points (read_commonroad
// checks that the bounds have equally many).
Polyline centre_line(const Lanelet& lanelet);

// The point of a polyline nearest to (x, y): its arc length from the start, the point, and the
// direction (rad) of the segment it lies on.
struct PolylinePoint {
  double arc, x, y, heading;
};
PolylinePoint nearest_point(const Polyline& line, double x, double y);
// The point at arc length `arc`, extrapolated along the end segments beyond either end.
PolylinePoint point_at(const Polyline& line, double arc);
double length(const Polyline& line);

// True if (x, y) lies inside the lanelet's outline (its left bound, then its right bound back).
bool contains(const Lanelet& lanelet, double x, double y);

// The lanelet a pose drives in: among those whose outline holds its position, the one whose
// centre line runs closest to its heading; if none holds it, the one whose centre line is
// nearest among those running within 90 degrees of the heading (or of all, if none does).
// nullptr only for a scene without lanelets.
const Lanelet* lane_of(const Scene& scene, const Pose& pose);

// The lane frame of a pose: the nearest point of its lane's centre line, heading along it
// (the Frame of the lane change and the emergency stop). Nothing for a scene without lanelets.
std::optional<Frame> lane_frame(const Scene& scene, const Pose& pose);

// Where a maneuver's reference frame lies in a traffic scene.
inline FrameReference frame_reference(const ManeuverSpec& m) {
  return std::visit([](const auto& x) { return std::decay_t<decltype(x)>::frame_reference; }, m);
}
// The maneuver's frame for an ego at `ego`, the one place a FrameReference becomes a Frame: the
// ego's pose (EgoPose), or `lane`, the frame of the ego's lane (EgoLane: lane_frame of its scene
// or its frames file's "lane"), which the caller must have (std::invalid_argument otherwise).
inline Frame maneuver_frame(FrameReference reference, const Pose& ego,
                            const std::optional<Frame>& lane) {
  if (reference == FrameReference::EgoPose) return {ego.x, ego.y, ego.heading};
  if (!lane) throw std::invalid_argument("maneuver_frame: an ego-lane maneuver without its lane");
  return *lane;
}

// The centre line of `start` followed by its successors' as far as `distance` metres past
// `start`'s beginning (or where a lanelet has no successor): at a fork, the successor whose
// first segment turns least from the path's last. Each lanelet is taken at most once.
Polyline lane_path(const Scene& scene, const Lanelet& start, double distance);

}  // namespace hjzones
