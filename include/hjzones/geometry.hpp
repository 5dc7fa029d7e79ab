// Geometry in the world, without dynamics: poses, the reference frame a maneuver's zone
// coordinates are measured in, and the maps between world and frame coordinates (what the
// systems, the scenes and the queries share; world.hpp adds the ego's reference trajectories).
//
// World frame: x east, y north, headings counter-clockwise from x, in radians. A maneuver maps
// the world poses of the ego and of another object, and its reference Frame (the lane for the
// lane change and the emergency stop, the rail's start for the turn), to its joint coordinates
// (joint_state) and back (world_poses); maneuver.hpp lists the members and docs/zones.md,
// "Frames", the conventions.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

namespace hjzones {

// A vehicle in the world: position (m), heading (rad), speed (m/s).
struct Pose {
  double x, y, heading, speed;
};

// The ego's and the other object's poses, as world_poses returns them.
struct WorldPoses {
  Pose ego, contender;
};

// A maneuver's reference in the world: an origin (m) and the direction (rad) of its x axis.
struct Frame {
  double x, y, heading;
};

// Where a maneuver's reference Frame lies in a traffic scene (scene.hpp).
enum class FrameReference {
  EgoLane,  // on the ego lane's centre line, at the point nearest the ego, heading along it
  EgoPose,  // at the ego's pose: the maneuver starts where the ego is (the turn's rail start)
};

// The angle a + 2 pi k in [-pi, pi).
inline double wrap_angle(double a) {
  constexpr double two_pi = 2 * std::numbers::pi;
  const double w = a - two_pi * std::floor((a + std::numbers::pi) / two_pi);
  return w < std::numbers::pi ? w : w - two_pi;  // floor's rounding can land on +pi
}

// Coordinates of a world point in `frame`: along its x axis and to its left.
inline std::array<double, 2> to_frame(const Frame& frame, double x, double y) {
  const double c = std::cos(frame.heading), s = std::sin(frame.heading);
  const double dx = x - frame.x, dy = y - frame.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

// The world point at coordinates (along, left) of `frame`.
inline std::array<double, 2> from_frame(const Frame& frame, double along, double left) {
  const double c = std::cos(frame.heading), s = std::sin(frame.heading);
  return {frame.x + c * along - s * left, frame.y + s * along + c * left};
}

}  // namespace hjzones
