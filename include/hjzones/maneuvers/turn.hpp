// 90-degree turn: the ego follows a rail of constant radius and reaches the target heading by
// the horizon (or exactly at it). Joint model: the rail frame (systems/rail.hpp).
//
// Maneuver set: G_E(psi_E) = R sign(psi_des) (psi_des - psi_E), <= 0 iff the heading has reached
// psi_des. In metres of rail arc rather than radians: the same zero sub-level set, on the
// scale of G_col, so that max(V_E, G_col) has no plateau of a fraction of a metre that the
// grid's dissipation would erode (on the demo grid it halved the zone even where the turn was
// already complete).
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "hjzones/maneuver.hpp"
#include "hjzones/systems/rail.hpp"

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
  static constexpr Dissipation default_dissipation = Dissipation::GlobalLF;

  static constexpr double pi = std::numbers::pi;
  double rail_radius = 20.0;       // m
  double target_heading = pi / 2;  // rad, psi_des (its sign gives the side: > 0 is to the left)

  static constexpr std::array<Parameter<Turn>, 2> parameters{{
      {"rail_radius", &Turn::rail_radius, "rail_radius", "> 0 (m)", constraints::positive},
      {"target_heading", &Turn::target_heading, "target_heading",
       "!= 0 with |target_heading| <= pi (rad)",
       [](double v) { return v != 0 && std::abs(v) <= pi; }},
  }};

  // A left turn; docs/scenarios.md explains the bounds.
  static constexpr std::array<AxisDefault, 6> axes{{
      {"x_R", "m", -48.0, 72.0, 31},
      {"y_R", "m", -48.0, 76.0, 32, AxisRole::Free, true},
      {"psi_E", "rad", -0.4, 2.4, 8, AxisRole::Free, true},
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

  struct Model {
    systems::RailEgo ego;
    Joint joint;
    double psi_des, r_col;
    template <class T>
    T completion(const Point<T, 2>& z) const {
      return T(ego.radius) * turn_completion(z.x[0], T(psi_des));
    }
    template <class T>
    T collision(const Point<T, 6>& z) const {
      return systems::rail_collision(z.x[0], z.x[1], T(r_col));
    }
  };
  Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
              double r_col) const {
    return {systems::RailEgo(ego, rail_radius, turn_sign()),
            systems::RailJoint(ego, contender, rail_radius, turn_sign()), target_heading, r_col};
  }
};

}  // namespace hjzones::maneuvers
