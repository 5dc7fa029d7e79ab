// Lane change: the ego moves from its lane (centre y = 0) into the target lane and is within
// its tolerance of the target lane's centre by the horizon (or exactly at it). Joint model: the
// lane frame (systems/lane_frame.hpp), collision in the lane frame's plane.
//
// Maneuver set: G_E(y_E) = |y_E - y_des| - dy, <= 0 iff the ego is in the target lane.
// Optionally the heading limit of lane_frame_maneuver.hpp.
//
// Frame: the lane frame of a lane reference (a point on the ego lane's centre line and the
// lane's direction); the target lane's centre is target_lane to its left.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "hjzones/maneuver.hpp"
#include "hjzones/maneuvers/lane_frame_maneuver.hpp"
#include "hjzones/systems/lane_frame.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones::maneuvers {

// Maneuver-completion level function (<= 0 iff within dy of the target lane's centre y_des).
template <class T>
inline T lane_change_completion(T y_E, T y_des, T dy) {
  return std::abs(y_E - y_des) - dy;
}

struct LaneChange : LaneFrameManeuver {
  static constexpr std::string_view name = "lane_change";
  static constexpr std::string_view title = "lane change";
  static constexpr double default_horizon = 3.0;  // s
  static systems::VehicleLimits default_limits() { return {}; }
  // Lax-Friedrichs erodes the zone's thin sets (docs/results.md).
  static constexpr Dissipation default_dissipation = Dissipation::Godunov;

  double target_lane = 3.6;     // m, y_des (its sign gives the side: > 0 is to the left)
  double lane_tolerance = 0.8;  // m, dy

  static constexpr std::array<Parameter<LaneChange>, 3> parameters{{
      {"target_lane", &LaneChange::target_lane, "target_lane", "(m), finite", constraints::finite},
      {"tolerance", &LaneChange::lane_tolerance, "lane_tolerance", "> 0 (m)",
       constraints::positive},
      {"heading_limit", &LaneChange::heading_limit, "heading_limit", heading_limit_constraint,
       constraints::non_negative},
  }};

  // A left lane change: the target lane at y = +3.6 m; docs/scenarios.md explains the bounds.
  static constexpr double pi = std::numbers::pi;
  static constexpr std::array<AxisDefault, 7> axes{{
      {"x_R", "m", -50.0, 95.0, 30},
      {"y_E", "m", -1.2, 6.0, 7, AxisRole::Free, true},
      {"y_C", "m", -5.4, 9.0, 9, AxisRole::Free, true},
      {"psi_E", "rad", -0.6, 0.6, 5},
      {"psi_C", "rad", -pi, pi, 8, AxisRole::Periodic},
      {"v_E", "m/s", 0.0, 15.0, 5, AxisRole::EgoSpeed},
      {"v_C", "m/s", 0.0, 15.0, 5, AxisRole::ContenderSpeed},
  }};
  static_assert(names_match<Joint>(axes));

  bool mirrored() const { return target_lane < 0; }
  std::optional<ParameterProblem> check(const systems::VehicleLimits&) const { return {}; }

  // The ego's fixed trajectory of the paper's Table I protocol (the ego follows a trajectory
  // that completes the maneuver, the contender is adversarial): from start = (y_E, psi_E, v_E)
  // over [0, horizon], lane tracking onto the target lane's centre at the constant
  // acceleration `accel` (m/s^2; 0 keeps the speed), saturated at the speed bounds.
  // The protocol's reference trajectories: their `accel` (m/s^2), braking, the speed kept, and
  // speeding up while changing lane.
  static constexpr std::string_view profile_name = "a_E";
  std::vector<double> default_profiles(const systems::VehicleLimits& ego) const {
    return {ego.accel_min / 4, 0.0, ego.accel_max / 2};
  }
  EgoTrajectory<3> reference_trajectory(const systems::VehicleLimits& ego,
                                        const std::array<double, 3>& start, double horizon,
                                        double accel = 0.0) const {
    return simulate_ego(systems::LaneFrameEgo(ego), start, horizon, reference_step,
                        [&](const std::array<double, 3>& z) {
                          return systems::VehicleInputs<double>{
                              accel, systems::lane_tracking_steer(ego, z, target_lane)};
                        });
  }

  struct Model : LaneFrameZoneModel {
    double y_des, dy;
    // The maneuver-free baseline's model: the ego's heading free of the box's psi_E bounds (the
    // baseline drops the heading limit with the maneuver); the protocol's ego on it drives the
    // lane change's reference trajectories, as on the zone.
    systems::LaneFrameFreeHeadingJoint free_joint;
    template <class T>
    T completion(const Point<T, 3>& z) const {
      return lane_change_completion(z.x[0], T(y_des), T(dy));
    }
  };
  Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
              double r_col) const {
    return {zone_model(ego, contender, r_col), target_lane, lane_tolerance,
            systems::LaneFrameFreeHeadingJoint(ego, contender)};
  }
};

}  // namespace hjzones::maneuvers
