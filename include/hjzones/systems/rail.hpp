// The rail frame: the ego on a rail of constant radius, the contender a free kinematic bicycle;
// both players minimising, speeds saturated at their bounds (vehicle.hpp). Used by the
// 90-degree turn (maneuvers/turn.hpp); docs/zones.md states the models.
//
// The ego drives on a rail of constant radius: curvature kappa = turn_sign / radius,
// turn_sign = +1 for a left turn (psi increasing), -1 for a right turn. Should a turn need a
// heading-dependent curvature kappa(psi_E), it will be a tabulated per-axis
// array (one value per psi_E grid node, like the sin/cos tables), never a std::function
// called per point. The ego's steering is then fixed by the rail, delta_E = atan(d_E kappa);
// the constructor checks that it is within the ego's steer_max.
//
// RailEgo, state (psi_E, v_E):
//   psi_E' = v_E kappa,  v_E' = a_E
//   H = p_psi v_E kappa + min_{a in A_E(v_E)} p_v a
//
// RailJoint, state (x_R, y_R, psi_E, psi_C, v_E, v_C), relative position C - E in a fixed frame:
//   x_R'   = v_C cos psi_C - v_E cos psi_E
//   y_R'   = v_C sin psi_C - v_E sin psi_E
//   psi_E' = v_E kappa
//   psi_C' = v_C tan(delta_C) / d_C
//   v_E'   = a_E
//   v_C'   = a_C
//   H = p_0 (v_C cos psi_C - v_E cos psi_E) + p_1 (v_C sin psi_C - v_E sin psi_E)
//       + p_2 v_E kappa - |p_3 v_C| tan(steer_max_C) / d_C
//       + min_{a in A_E(v_E)} p_4 a + min_{a in A_C(v_C)} p_5 a
//
// As in lane_change.hpp, set limits and the rail through the constructor (it validates them
// and caches kappa, the rail's steering angle and tan(steer_max) / wheelbase).
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hjzones/system.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones::systems {

// Collision level function: centre distance minus r_col.
template <class T>
inline T rail_collision(T x_R, T y_R, T r_col) {
  return std::sqrt(x_R * x_R + y_R * y_R) - r_col;
}

// The rates of the relative position (x_R, y_R) = C - E in a fixed frame, both vehicles at their
// headings and speeds (axes 0..3 of the fixed-frame joint states: x_R, y_R, psi_E, psi_C, v_E at
// 4 and v_C at 5): v_C (cos psi_C, sin psi_C) - v_E (cos psi_E, sin psi_E).
template <class T>
inline std::array<T, 2> relative_position_rates(const Point<T, 6>& x) {
  const T ve = x.x[4], vc = x.x[5];
  return {vc * x.cos[3] - ve * x.cos[2], vc * x.sin[3] - ve * x.sin[2]};
}

// The largest change of rail_collision over a grid cell of spacings hx, hy centred on a node:
// the distance is 1-Lipschitz in (x_R, y_R), so half the cell's diagonal.
inline double rail_collision_cell_margin(double hx, double hy) {
  return std::hypot(hx, hy) / 2;
}

// Validates a rail (radius > 0, turn_sign = +/-1, drivable within the ego's steer_max) and
// returns its curvature turn_sign / radius; throws std::invalid_argument naming context.
inline double rail_curvature(const VehicleLimits& ego, double radius, int turn_sign,
                             const std::string& context) {
  if (!(radius > 0))
    throw std::invalid_argument(context + ": radius must be > 0, got " + std::to_string(radius));
  if (turn_sign != 1 && turn_sign != -1)
    throw std::invalid_argument(context + ": turn_sign must be +1 (left) or -1 (right), got " +
                                std::to_string(turn_sign));
  if (std::atan(ego.wheelbase / radius) > ego.steer_max)
    throw std::invalid_argument(context + ": radius " + std::to_string(radius) +
                                " needs more steering than ego steer_max " +
                                std::to_string(ego.steer_max));
  return turn_sign / radius;
}

struct RailEgo {
  static constexpr int dimension = 2;
  static constexpr int speed_axis = 1;  // v_E
  VehicleLimits ego;
  double radius;
  int turn_sign;
  double curvature;   // turn_sign / radius, cached
  double rail_steer;  // atan(ego.wheelbase * curvature), cached

  RailEgo(const VehicleLimits& ego_limits, double rail_radius, int sign)
      : ego(ego_limits), radius(rail_radius), turn_sign(sign), curvature(0), rail_steer(0) {
    ego.validate("RailEgo ego");
    curvature = rail_curvature(ego, radius, turn_sign, "RailEgo");
    rail_steer = std::atan(ego.wheelbase * curvature);
  }

  // Throws std::invalid_argument for bad limits, std::logic_error for a stale cache.
  void validate() const {
    ego.validate("RailEgo ego");
    if (curvature != rail_curvature(ego, radius, turn_sign, "RailEgo") ||
        rail_steer != std::atan(ego.wheelbase * curvature))
      throw std::logic_error("RailEgo: parameters changed after construction; construct anew");
  }

  template <class T>
  T hamiltonian(const Point<T, 2>& x, const std::array<T, 2>& p) const {
    const T v = x.x[1];
    return p[0] * v * T(curvature) + min_accel_term(ego, v, p[1]);
  }
  template <class T>
  std::array<T, 2> partial_bounds(const Point<T, 2>& x) const {
    const T v = x.x[1];
    return {std::abs(v * T(curvature)), max_abs_accel(ego, v)};
  }
  // Separable (system.hpp): each axis' rate over the inputs.
  template <class T>
  std::array<RateRange<T>, 2> rate_ranges(const Point<T, 2>& x) const {
    const T v = x.x[1], turn = v * T(curvature);
    return {RateRange<T>{turn, turn}, admissible_accel(ego, v)};
  }
  // The minimising acceleration, and the steering the rail imposes.
  template <class T>
  VehicleInputs<T> optimal_inputs(const Point<T, 2>& x, const std::array<T, 2>& p) const {
    return {argmin_accel(ego, x.x[1], p[1]), T(rail_steer)};
  }
  // f(x, u); the steering input is ignored (the rail fixes it).
  template <class T>
  std::array<T, 2> dynamics(const Point<T, 2>& x, const VehicleInputs<T>& u) const {
    return {x.x[1] * T(curvature), u.accel};
  }
};

struct RailJoint {
  static constexpr int dimension = 6;
  // The joint axes holding the ego model's axes (psi_E, v_E), in the ego model's order.
  static constexpr std::array<int, 2> ego_axes{2, 4};
  static constexpr int ego_speed_axis = 4, contender_speed_axis = 5;  // v_E, v_C
  static constexpr bool ego_steers = false;  // the rail fixes the ego's steering
  static constexpr std::array<std::string_view, 6> axis_names{"x_R",   "y_R", "psi_E",
                                                              "psi_C", "v_E", "v_C"};
  // Zone grids store (y_R, psi_E, psi_C, v_E, v_C, x_R): x_R contiguous.
  static constexpr std::array<int, 6> storage_order{1, 2, 3, 4, 5, 0};
  // Axes whose rate takes no input (rate_ranges' lo == hi): their Godunov flux is upwinding.
  static constexpr std::array<bool, 6> drift_axes{true, true, true, false, false, false};

  VehicleLimits ego;
  VehicleLimits contender;
  double radius;
  int turn_sign;
  double curvature;            // turn_sign / radius, cached
  double rail_steer;           // atan(ego.wheelbase * curvature), cached
  double contender_turn_gain;  // tan(contender.steer_max) / contender.wheelbase, cached

  RailJoint(const VehicleLimits& ego_limits, const VehicleLimits& contender_limits,
            double rail_radius, int sign)
      : ego(ego_limits),
        contender(contender_limits),
        radius(rail_radius),
        turn_sign(sign),
        curvature(0),
        rail_steer(0),
        contender_turn_gain(0) {
    ego.validate("RailJoint ego");
    contender.validate("RailJoint contender");
    curvature = rail_curvature(ego, radius, turn_sign, "RailJoint");
    rail_steer = std::atan(ego.wheelbase * curvature);
    contender_turn_gain = contender.turn_gain();
  }

  // Throws std::invalid_argument for bad limits, std::logic_error for a stale cache.
  void validate() const {
    ego.validate("RailJoint ego");
    contender.validate("RailJoint contender");
    if (curvature != rail_curvature(ego, radius, turn_sign, "RailJoint") ||
        rail_steer != std::atan(ego.wheelbase * curvature) ||
        contender_turn_gain != contender.turn_gain())
      throw std::logic_error("RailJoint: parameters changed after construction; construct anew");
  }

  template <class T>
  T hamiltonian(const Point<T, 6>& x, const std::array<T, 6>& p) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return p[0] * dx + p[1] * dy + p[2] * ve * T(curvature) +
           min_steering_term(p[3], vc, T(contender_turn_gain)) + min_accel_term(ego, ve, p[4]) +
           min_accel_term(contender, vc, p[5]);
  }
  template <class T>
  std::array<T, 6> partial_bounds(const Point<T, 6>& x) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return {std::abs(dx),
            std::abs(dy),
            std::abs(ve * T(curvature)),
            std::abs(vc) * T(contender_turn_gain),
            max_abs_accel(ego, ve),
            max_abs_accel(contender, vc)};
  }
  // Separable (system.hpp): each axis' rate over the inputs.
  template <class T>
  std::array<RateRange<T>, 6> rate_ranges(const Point<T, 6>& x) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    const T turn = ve * T(curvature);
    return {RateRange<T>{dx, dx},      RateRange<T>{dy, dy},
            RateRange<T>{turn, turn},  steering_rate_range(vc, T(contender_turn_gain)),
            admissible_accel(ego, ve), admissible_accel(contender, vc)};
  }
  // The minimising inputs (the ego's steering is the rail's); 0 where a coefficient vanishes.
  template <class T>
  JointInputs<T> optimal_inputs(const Point<T, 6>& x, const std::array<T, 6>& p) const {
    const T ve = x.x[4], vc = x.x[5];
    return {{argmin_accel(ego, ve, p[4]), T(rail_steer)},
            {argmin_accel(contender, vc, p[5]), argmin_steer(contender, vc, p[3])}};
  }
  // f(x, u); the ego's steering input is ignored (the rail fixes it). One tan call.
  template <class T>
  std::array<T, 6> dynamics(const Point<T, 6>& x, const JointInputs<T>& u) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return {dx,
            dy,
            ve * T(curvature),
            vc * std::tan(u.contender.steer) / T(contender.wheelbase),
            u.ego.accel,
            u.contender.accel};
  }
};

}  // namespace hjzones::systems
