// Emergency stop, the minimal-risk maneuver of an automated vehicle: the ego brakes to a stop
// (speed at most stop_speed) by the horizon (or exactly at it) and keeps its centre within
// lane_tolerance of its lane's centre (y = 0) until it has stopped. Joint model: the lane frame
// (systems/lane_frame.hpp), like the lane change.
//
// Maneuver set, a reach-avoid problem:
//   G_E(v_E) = v_E - v_stop          <= 0 iff stopped (m/s);
//   c(y_E)   = |y_E| - dy            > 0 where the ego has left its lane (m),
// the constraint held by the ego's value V_E (zone_engine.hpp says why not on the joint grid): a
// trajectory that leaves the lane after the collision and before it stops does not complete
// the maneuver. Optionally the heading limit of lane_frame_maneuver.hpp.
//
// Frame: the lane frame of a lane reference (a point on the ego lane's centre line and the
// lane's direction), as for the lane change.
#pragma once

#include <array>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "hjzones/maneuver.hpp"
#include "hjzones/maneuvers/lane_frame_maneuver.hpp"
#include "hjzones/systems/lane_frame.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones::maneuvers {

struct EmergencyStop : LaneFrameManeuver {
  static constexpr std::string_view name = "emergency_stop";
  static constexpr std::string_view title = "emergency stop";
  static constexpr double default_horizon = 3.0;  // s
  static systems::VehicleLimits default_limits() { return {}; }
  // The Godunov flux adds no dissipation across the lane constraint's kink at psi_E = 0 (global
  // Lax-Friedrichs eroded the zone to 10.3 % of the demo grid, local LF to 33.8 %; on the demo
  // grid Godunov cut the protocol's false negatives from 16.8 % to 2.4 %, docs/results.md).
  static constexpr Dissipation default_dissipation = Dissipation::Godunov;

  double stop_speed = 0.5;      // m/s, v_stop: at most this counts as stopped
  double lane_tolerance = 0.8;  // m, dy: the ego's centre within this of its lane's centre

  static constexpr std::array<Parameter<EmergencyStop>, 3> parameters{{
      {"stop_speed", &EmergencyStop::stop_speed, "stop_speed", "> 0 (m/s)", constraints::positive},
      {"tolerance", &EmergencyStop::lane_tolerance, "lane_tolerance", "> 0 (m)",
       constraints::positive},
      {"heading_limit", &EmergencyStop::heading_limit, "heading_limit", heading_limit_constraint,
       constraints::non_negative},
  }};

  // Symmetric about the ego's lane; x_R covers a contender closing from behind or oncoming for
  // 3 s at 15 m/s and the ego's travel while it stops; y_C the lanes on both sides.
  // docs/scenarios.md explains the bounds.
  static constexpr double pi = std::numbers::pi;
  static constexpr std::array<AxisDefault, 7> axes{{
      {"x_R", "m", -50.0, 75.0, 26},
      {"y_E", "m", -1.6, 1.6, 5},
      {"y_C", "m", -5.4, 5.4, 7},
      {"psi_E", "rad", -0.6, 0.6, 5},
      {"psi_C", "rad", -pi, pi, 8, AxisRole::Periodic},
      {"v_E", "m/s", 0.0, 15.0, 5, AxisRole::EgoSpeed},
      {"v_C", "m/s", 0.0, 15.0, 5, AxisRole::ContenderSpeed},
  }};
  static_assert(names_match<Joint>(axes));

  bool mirrored() const { return false; }
  // A stop speed the ego cannot reach would leave an empty maneuver set.
  std::optional<ParameterProblem> check(const systems::VehicleLimits& ego) const {
    if (stop_speed > ego.speed_min) return {};
    return ParameterProblem{"stop_speed",
                            fmt::format("emergency_stop.stop_speed = {} m/s must be above "
                                        "ego.speed_min = {} m/s",
                                        stop_speed, ego.speed_min)};
  }

  // The ego's fixed trajectory of the paper's Table I protocol (the ego follows a trajectory
  // that completes the maneuver, the contender is adversarial): from start = (y_E, psi_E, v_E)
  // over [0, horizon], braking at `deceleration` (m/s^2, > 0; none: full braking,
  // -ego.accel_min) down to ego.speed_min, lane tracking onto the lane's centre so that the
  // constraint |y_E| <= dy holds on the way. Throws std::invalid_argument for a deceleration
  // that is not > 0.
  // The protocol's reference trajectories: their `deceleration` (m/s^2), full, three quarters
  // and half braking.
  static constexpr std::string_view profile_name = "deceleration";
  std::vector<double> default_profiles(const systems::VehicleLimits& ego) const {
    return {-ego.accel_min, -0.75 * ego.accel_min, -0.5 * ego.accel_min};
  }
  EgoTrajectory<3> reference_trajectory(const systems::VehicleLimits& ego,
                                        const std::array<double, 3>& start, double horizon,
                                        std::optional<double> deceleration = {}) const {
    if (deceleration && !(*deceleration > 0))
      throw std::invalid_argument("emergency_stop: deceleration must be > 0, got " +
                                  std::to_string(*deceleration));
    const double accel = deceleration ? -*deceleration : ego.accel_min;
    return simulate_ego(
        systems::LaneFrameEgo(ego), start, horizon, reference_step,
        [&](const std::array<double, 3>& z) {
          return systems::VehicleInputs<double>{accel, systems::lane_tracking_steer(ego, z, 0.0)};
        });
  }

  struct Model : LaneFrameZoneModel {
    double v_stop, dy;
    // The maneuver-free baseline's model: the ego's heading free of the box's psi_E bounds, as
    // the lane change's (the baseline asks neither the stop nor the lane).
    systems::LaneFrameFreeHeadingJoint free_joint;
    template <class T>
    T completion(const Point<T, 3>& z) const {
      return z.x[2] - T(v_stop);
    }
    template <class T>
    T constraint(const Point<T, 3>& z) const {
      return std::abs(z.x[0]) - T(dy);
    }
  };
  Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
              double r_col) const {
    return {zone_model(ego, contender, r_col), stop_speed, lane_tolerance,
            systems::LaneFrameFreeHeadingJoint(ego, contender)};
  }
};

}  // namespace hjzones::maneuvers
