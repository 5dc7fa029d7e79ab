// 90-degree turn: the ego follows a rail of constant radius and reaches the target heading by
// the horizon (or exactly at it). Joint model: the rail frame (systems/rail.hpp).
//
// Maneuver set: G_E(psi_E) = R sign(psi_des) (psi_des - psi_E), <= 0 iff the heading has reached
// psi_des. In metres of rail arc rather than radians: the same zero sub-level set, on the
// scale of G_col, so that max(V_E, G_col) has no plateau of a fraction of a metre that the
// grid's dissipation would erode (on the demo grid it halved the zone even where the turn was
// already complete).
//
// The rail may end: with psi_end = rail_end > 0 the ego also keeps turn_sign psi_E <= psi_end
// from the start until the collision or the turn's completion, whichever is later (a 90-degree
// turn does not circle on past psi_end), the path constraint
// p(psi_E) = R (turn_sign psi_E - psi_end), in metres of rail arc like G_E. With psi_end at the
// psi_E axis's far bound the box's face there is the rail's end, not a cut through the model.
//
// Frame: the rail's start, the ego's pose where the rail begins (psi_E = 0); its heading is the
// joint frame's x axis, and the rail's centre lies rail_radius to its left for a left turn, to
// its right for a right one. The ego at rail heading psi_E sits at centre + R turn_sign
// (sin(h + psi_E), -cos(h + psi_E)), h the start's heading, with world heading h + psi_E.
#pragma once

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
#include "hjzones/systems/free_ego.hpp"
#include "hjzones/systems/rail.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones::maneuvers {

// Maneuver-completion level function in radians, sign(psi_des) (psi_des - psi_E) (<= 0 iff the
// heading has reached psi_des). sign(0) is taken as +1.
template <class T>
inline T turn_completion(T psi_E, T psi_des) {
  const T s = psi_des < T(0) ? T(-1) : T(1);
  return s * (psi_des - psi_E);
}

struct Turn {
  static constexpr std::string_view name = "turn";
  static constexpr std::string_view title = "90-degree turn";
  using Joint = systems::RailJoint;               // the joint model it runs on
  static constexpr double default_horizon = 4.0;  // s
  static systems::VehicleLimits default_limits() { return {.speed_max = 10}; }
  // Lax-Friedrichs erodes the zone's thin sets (docs/results.md).
  static constexpr Dissipation default_dissipation = Dissipation::Godunov;

  static constexpr double pi = std::numbers::pi;
  double rail_radius = 20.0;       // m
  double target_heading = pi / 2;  // rad, psi_des (its sign gives the side: > 0 is to the left)
  double rail_end = 0;             // rad, psi_end (along the turn); 0: the rail does not end

  static constexpr std::array<Parameter<Turn>, 3> parameters{{
      {"rail_radius", &Turn::rail_radius, "rail_radius", "> 0 (m)", constraints::positive},
      {"target_heading", &Turn::target_heading, "target_heading",
       "!= 0 with |target_heading| <= pi (rad)",
       [](double v) { return v != 0 && std::abs(v) <= pi; }},
      {"rail_end", &Turn::rail_end, "rail_end", ">= 0 (rad; 0: none)", constraints::non_negative},
  }};

  // A left turn; docs/scenarios.md explains the bounds.
  static constexpr std::array<AxisDefault, 6> axes{{
      {"x_R", "m", -48.0, 72.0, 31},
      {"y_R", "m", -48.0, 76.0, 32, AxisRole::Free, true},
      {"psi_E", "rad", -0.8, 2.4, 9, AxisRole::Free, true},
      {"psi_C", "rad", -pi, pi, 12, AxisRole::Periodic},
      {"v_E", "m/s", 0.0, 10.0, 4, AxisRole::EgoSpeed},
      {"v_C", "m/s", 0.0, 10.0, 4, AxisRole::ContenderSpeed},
  }};
  static_assert(names_match<Joint>(axes));

  bool mirrored() const { return target_heading < 0; }
  int turn_sign() const { return target_heading < 0 ? -1 : 1; }

  // The rail must be drivable within the ego's steering limit.
  std::optional<ParameterProblem> check(const systems::VehicleLimits& ego) const {
    if (!(std::atan(ego.wheelbase / rail_radius) > ego.steer_max)) return {};
    return ParameterProblem{
        "rail_radius",
        fmt::format("the rail of radius turn.rail_radius = {} m needs a steering angle "
                    "atan(wheelbase / radius) = {:.4f} rad above ego.steer_max = {} rad",
                    rail_radius, std::atan(ego.wheelbase / rail_radius), ego.steer_max)};
  }

  // The rail must reach the target heading and end within the psi_E axis: an end beyond it
  // would constrain nothing the box does not already cut off.
  std::optional<ParameterProblem> check_grid(const std::vector<Axis>& grid) const {
    if (rail_end == 0) return {};
    constexpr int psi_axis = 2;
    static_assert(Joint::axis_names[psi_axis] == std::string_view("psi_E"));
    const Axis& psi = grid[psi_axis];
    const double far = mirrored() ? -psi.lower : psi.upper;  // the bound along the turn
    if (rail_end < std::abs(target_heading))
      return ParameterProblem{"rail_end",
                              fmt::format("= {} rad must reach |target_heading| = {} rad", rail_end,
                                          std::abs(target_heading))};
    if (rail_end > far + 1e-12)
      return ParameterProblem{
          "rail_end", fmt::format("= {} rad must lie within the psi_E axis [{}, {}]", rail_end,
                                  psi.lower, psi.upper)};
    return {};
  }

  // In a scene the turn starts where the ego is: the rail's start is the ego's pose.
  static constexpr FrameReference frame_reference = FrameReference::EgoPose;
  // The joint state (x_R, y_R, psi_E, psi_C, v_E, v_C) of the ego's and the contender's world
  // poses: x_R, y_R the contender's position relative to the ego's in the frame of
  // `rail_start`, psi_C its heading relative to the start's in [-pi, pi). psi_E is the heading
  // reached along the rail, the ego's heading relative to the start's and not wrapped: a world
  // heading cannot tell laps apart, so psi_E is taken with turn_sign psi_E in [-pi/2, 3 pi/2),
  // from a quarter turn before the start to three quarters past it (the default psi_E axis
  // and every target_heading lie within). The ego's position enters only through x_R, y_R.
  std::array<double, 6> joint_state(const Pose& ego, const Pose& contender,
                                    const Frame& rail_start) const {
    constexpr double quarter = pi / 2;
    const double s = turn_sign();
    const double ahead = s * (ego.heading - rail_start.heading);  // along the turn, mod 2 pi
    const std::array<double, 2> r =
        to_frame({0.0, 0.0, rail_start.heading}, contender.x - ego.x, contender.y - ego.y);
    return {r[0],
            r[1],
            s * (wrap_angle(ahead - quarter) + quarter),
            wrap_angle(contender.heading - rail_start.heading),
            ego.speed,
            contender.speed};
  }
  // The world poses of a joint state: the ego on the rail at the point of heading psi_E, the
  // contender at (x_R, y_R) from it in the start's frame. Headings in [-pi, pi).
  WorldPoses world_poses(const std::array<double, 6>& z, const Frame& rail_start) const {
    const double s = turn_sign(), h = rail_start.heading, psi = h + z[2];
    const std::array<double, 2> centre = from_frame(rail_start, 0.0, s * rail_radius);
    const Pose ego{centre[0] + s * rail_radius * std::sin(psi),
                   centre[1] - s * rail_radius * std::cos(psi), wrap_angle(psi), z[4]};
    const std::array<double, 2> c = from_frame({ego.x, ego.y, h}, z[0], z[1]);
    return {ego, {c[0], c[1], wrap_angle(h + z[3]), z[5]}};
  }

  // The ego's fixed trajectory of the paper's Table I protocol (the ego follows a trajectory
  // that completes the maneuver, the contender is adversarial): from start = (psi_E, v_E) over
  // [0, horizon], along the rail (which fixes the steering) at the constant acceleration
  // `accel` (m/s^2; 0 keeps the speed), saturated at the speed bounds.
  // The protocol's reference trajectories: their `accel` (m/s^2), gentle braking, the speed
  // kept, and two accelerations (a slow start completes the turn only when speeding up).
  static constexpr std::string_view profile_name = "a_E";
  std::vector<double> default_profiles(const systems::VehicleLimits& ego) const {
    return {ego.accel_min / 6, 0.0, ego.accel_max / 2, ego.accel_max};
  }
  EgoTrajectory<2> reference_trajectory(const systems::VehicleLimits& ego,
                                        const std::array<double, 2>& start, double horizon,
                                        double accel = 0.0) const {
    const systems::RailEgo rail(ego, rail_radius, turn_sign());
    return simulate_ego(rail, start, horizon, reference_step, [&](const std::array<double, 2>&) {
      return systems::VehicleInputs<double>{accel, rail.rail_steer};
    });
  }

  // The largest change of the centre distance over a grid cell (half its x_R, y_R diagonal).
  static double collision_cell_margin(const std::vector<Axis>& grid) {
    return systems::rail_collision_cell_margin(grid[0].spacing(), grid[1].spacing());
  }

  struct Model {
    systems::RailEgo ego;
    Joint joint;
    // The maneuver-free baseline's model: the ego off the rail (free_ego.hpp).
    systems::FreeEgoJoint free_joint;
    // Its ego's steering in the protocol (verification.hpp), each held at each profile: the
    // paper's "union of all dynamically feasible maneuvers" sampled as the rail's turn, straight
    // on and the mirrored turn.
    std::array<double, 3> free_steerings() const { return {ego.rail_steer, 0.0, -ego.rail_steer}; }
    double psi_des, r_col;
    double psi_end = 0;  // rad, the rail's end; 0: none
    template <class T>
    T completion(const Point<T, 2>& z) const {
      return T(ego.radius) * turn_completion(z.x[0], T(psi_des));
    }
    bool path_constrained() const { return psi_end > 0; }
    template <class T>
    T path_constraint(const Point<T, 2>& z) const {
      return psi_end > 0 ? T(ego.radius) * (T(ego.turn_sign) * z.x[0] - T(psi_end))
                         : -std::numeric_limits<T>::infinity();
    }
    template <class T>
    T collision(const Point<T, 6>& z) const {
      return systems::rail_collision(z.x[0], z.x[1], T(r_col));
    }
  };
  Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
              double r_col) const {
    return {systems::RailEgo(ego, rail_radius, turn_sign()),
            systems::RailJoint(ego, contender, rail_radius, turn_sign()),
            systems::FreeEgoJoint(ego, contender),
            target_heading,
            r_col,
            rail_end};
  }
};

}  // namespace hjzones::maneuvers
