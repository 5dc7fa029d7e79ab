// What the maneuvers on the lane frame (the lane change, the emergency stop) share: the joint
// model, the conversion of world poses to its coordinates and back, and in their zone models
// the ego and joint systems and the collision level function. Each maneuver derives from these
// and adds its own maneuver set.
//
// Both may limit the ego's heading: with psi_max = heading_limit > 0 the maneuver also asks
// |psi_E| <= psi_max from the start until it is complete or, if later, until the collision (a
// lane change or a stop in lane does not turn past it), the path constraint p(psi_E) = R_min
// (|psi_E| - psi_max), in metres of arc at the ego's tightest turn (R_min = wheelbase /
// tan(steer_max)), the scale of G_E and G_col.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "hjzones/geometry.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/maneuver.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/lane_frame.hpp"

namespace hjzones::maneuvers {

struct LaneFrameZoneModel {
  systems::LaneFrameEgo ego;  // (y_E, psi_E, v_E)
  systems::LaneFrameJoint joint;
  double r_col;
  double psi_max = 0;  // rad, the heading limit; 0: none
  double r_min = 0;    // m, the ego's tightest turn radius
  template <class T>
  T collision(const Point<T, 7>& z) const {
    return systems::lane_frame_collision(z.x[0], z.x[1], z.x[2], T(r_col));
  }
  bool path_constrained() const { return psi_max > 0; }
  template <class T>
  T path_constraint(const Point<T, 3>& z) const {
    return psi_max > 0 ? T(r_min) * (std::abs(z.x[1]) - T(psi_max))
                       : -std::numeric_limits<T>::infinity();
  }
};

struct LaneFrameManeuver {
  using Joint = systems::LaneFrameJoint;  // the joint model it runs on

  double heading_limit = 0;  // rad, psi_max; 0: the heading is not constrained
  static constexpr std::string_view heading_limit_constraint = ">= 0 (rad; 0: none)";

  // The grid must hold the headings the limit allows: a limit beyond the psi_E axis would
  // constrain nothing the box does not already cut off.
  std::optional<ParameterProblem> check_grid(const std::vector<Axis>& grid) const {
    constexpr int psi_axis = 3;
    static_assert(Joint::axis_names[psi_axis] == std::string_view("psi_E"));
    const Axis& psi = grid[psi_axis];
    if (heading_limit <= std::min(-psi.lower, psi.upper) + 1e-12) return {};
    return ParameterProblem{"heading_limit",
                            fmt::format("= {} rad must lie within the psi_E axis [{}, {}]",
                                        heading_limit, psi.lower, psi.upper)};
  }
  // What every lane-frame zone model holds, the heading limit included.
  LaneFrameZoneModel zone_model(const systems::VehicleLimits& ego,
                                const systems::VehicleLimits& contender, double r_col) const {
    return {systems::LaneFrameEgo(ego), systems::LaneFrameJoint(ego, contender), r_col,
            heading_limit, ego.wheelbase / std::tan(ego.steer_max)};
  }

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

}  // namespace hjzones::maneuvers
