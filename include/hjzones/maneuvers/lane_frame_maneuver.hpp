// What the maneuvers on the lane frame (the lane change, the emergency stop) share: the joint
// model, the conversion of world poses to its coordinates and back, and in their zone models
// the ego and joint systems and the collision level function. Each maneuver derives from these
// and adds its own maneuver set.
#pragma once

#include <array>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/lane_frame.hpp"
#include "hjzones/world.hpp"

namespace hjzones::maneuvers {

struct LaneFrameManeuver {
  using Joint = systems::LaneFrameJoint;  // the joint model it runs on

  // In a scene the lane is the ego's: its centre line's point nearest the ego.
  static constexpr FrameReference frame_reference = FrameReference::EgoLane;
  // The joint state of the ego's and the contender's world poses in the lane frame of `lane`,
  // and back (the ego placed at the lane reference's position along the road):
  // systems::lane_frame_joint_state and lane_frame_world_poses say the conventions.
  std::array<double, 7> joint_state(const Pose& ego, const Pose& contender,
                                    const Frame& lane) const {
    return systems::lane_frame_joint_state(ego, contender, lane);
  }
  WorldPoses world_poses(const std::array<double, 7>& z, const Frame& lane) const {
    return systems::lane_frame_world_poses(z, lane);
  }
  // The largest change of the centre distance over a grid cell of (x_R, y_E, y_C).
  static double collision_cell_margin(const std::vector<Axis>& grid) {
    return systems::lane_frame_collision_cell_margin(grid[0].spacing(), grid[1].spacing(),
                                                     grid[2].spacing());
  }
};

struct LaneFrameZoneModel {
  systems::LaneFrameEgo ego;  // (y_E, psi_E, v_E)
  systems::LaneFrameJoint joint;
  double r_col;
  template <class T>
  T collision(const Point<T, 7>& z) const {
    return systems::lane_frame_collision(z.x[0], z.x[1], z.x[2], T(r_col));
  }
};

}  // namespace hjzones::maneuvers
