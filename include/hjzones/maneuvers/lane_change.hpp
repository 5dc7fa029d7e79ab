// Lane change: the ego moves from its lane (centre y = 0) into the target lane and is within
// its tolerance of the target lane's centre by the horizon (or exactly at it). Joint model: the
// lane frame (systems/lane_frame.hpp), collision in the lane frame's plane.
//
// Maneuver set: G_E(y_E) = |y_E - y_des| - dy, <= 0 iff the ego is in the target lane.
// With a heading limit psi_max > 0 the maneuver also asks |psi_E| <= psi_max from the start until
// it is complete (a lane change does not turn past it): the path constraint
// c(psi_E) = R_min (|psi_E| - psi_max), in metres of arc at the ego's tightest turn
// (R_min = wheelbase / tan(steer_max)), the scale of G_E and G_col.
//
// Frame: the lane frame of a lane reference (a point on the ego lane's centre line and the
// lane's direction); the target lane's centre is target_lane to its left.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "hjzones/grid.hpp"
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
  double heading_limit = 0;     // rad, psi_max; 0: the heading is not constrained

  static constexpr std::array<Parameter<LaneChange>, 3> parameters{{
      {"target_lane", &LaneChange::target_lane, "target_lane", "(m), finite", constraints::finite},
      {"tolerance", &LaneChange::lane_tolerance, "lane_tolerance", "> 0 (m)",
       constraints::positive},
      {"heading_limit", &LaneChange::heading_limit, "heading_limit", ">= 0 (rad; 0: none)",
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
    double psi_max;  // rad; 0: none
    double r_min;    // m, the ego's tightest turn radius
    template <class T>
    T completion(const Point<T, 3>& z) const {
      return lane_change_completion(z.x[0], T(y_des), T(dy));
    }
    bool path_constrained() const { return psi_max > 0; }
    template <class T>
    T path_constraint(const Point<T, 3>& z) const {
      return psi_max > 0 ? T(r_min) * (std::abs(z.x[1]) - T(psi_max))
                         : -std::numeric_limits<T>::infinity();
    }
  };
  Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
              double r_col) const {
    return {{systems::LaneFrameEgo(ego), systems::LaneFrameJoint(ego, contender), r_col},
            target_lane,
            lane_tolerance,
            heading_limit,
            ego.wheelbase / std::tan(ego.steer_max)};
  }
};

}  // namespace hjzones::maneuvers
