// The rail frame's joint state with the ego off its rail: both vehicles free kinematic bicycles,
// the relative position in a fixed frame, both players minimising, speeds saturated at their
// bounds (vehicle.hpp). The 90-degree turn's maneuver-free baseline runs on it (the paper's
// "baseline derivation in which the maneuver constraint is removed ... the union of all
// dynamically feasible maneuvers"): for the turn the rail is part of the maneuver.
//
// FreeEgoJoint, state (x_R, y_R, psi_E, psi_C, v_E, v_C), psi_E the ego's heading, periodic:
//   x_R'   = v_C cos psi_C - v_E cos psi_E
//   y_R'   = v_C sin psi_C - v_E sin psi_E
//   psi_E' = v_E tan(delta_E) / d_E
//   psi_C' = v_C tan(delta_C) / d_C
//   v_E'   = a_E
//   v_C'   = a_C
//   H = p_0 (v_C cos psi_C - v_E cos psi_E) + p_1 (v_C sin psi_C - v_E sin psi_E)
//       - |p_2 v_E| tan(steer_max_E) / d_E - |p_3 v_C| tan(steer_max_C) / d_C
//       + min_{a in A_E(v_E)} p_4 a + min_{a in A_C(v_C)} p_5 a
// The rail's psi_E' = v_E turn_sign / radius is one of the ego's rates (the rail needs less than
// steer_max), so every rail trajectory is one of these and V_free <= V_rail. The axes and their
// storage are the rail's (RailJoint), so that a baseline on this model reads like the zone and
// the verification simulates it with the same code (dynamics below). The lane frame's free ego
// (lane_frame.hpp) is this model too, in the lane frame with y_R = y_C - y_E: its baselines are
// solved on it.
//
// FreeEgo, state (psi_E, v_E): the ego alone, psi_E' = v_E tan(delta_E) / d_E, v_E' = a_E; what
// the protocol's ego drives off the rail (verification.hpp). It has no Hamiltonian: no grid
// solves it (the baseline asks no completion of the ego).
#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "hjzones/system.hpp"
#include "hjzones/systems/rail.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones::systems {

struct FreeEgoJoint {
  static constexpr int dimension = 6;
  static constexpr std::array<int, 2> ego_axes{2, 4};
  static constexpr int ego_speed_axis = 4, contender_speed_axis = 5;  // v_E, v_C
  static constexpr int ego_heading_axis = 2;  // psi_E: periodic on this model's grid
  static constexpr bool ego_steers = true;
  static constexpr std::array<std::string_view, 6> axis_names{"x_R",   "y_R", "psi_E",
                                                              "psi_C", "v_E", "v_C"};
  static constexpr std::array<int, 6> storage_order{1, 2, 3, 4, 5, 0};  // as the rail's
  static constexpr std::array<bool, 6> drift_axes{true, true, false, false, false, false};

  VehicleLimits ego;
  VehicleLimits contender;
  double ego_turn_gain;        // tan(ego.steer_max) / ego.wheelbase, cached
  double contender_turn_gain;  // tan(contender.steer_max) / contender.wheelbase, cached

  FreeEgoJoint(const VehicleLimits& ego_limits, const VehicleLimits& contender_limits)
      : ego(ego_limits), contender(contender_limits), ego_turn_gain(0), contender_turn_gain(0) {
    ego.validate("FreeEgoJoint ego");
    contender.validate("FreeEgoJoint contender");
    ego_turn_gain = ego.turn_gain();
    contender_turn_gain = contender.turn_gain();
  }

  template <class T>
  T hamiltonian(const Point<T, 6>& x, const std::array<T, 6>& p) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return p[0] * dx + p[1] * dy + min_steering_term(p[2], ve, T(ego_turn_gain)) +
           min_steering_term(p[3], vc, T(contender_turn_gain)) + min_accel_term(ego, ve, p[4]) +
           min_accel_term(contender, vc, p[5]);
  }
  template <class T>
  std::array<T, 6> partial_bounds(const Point<T, 6>& x) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return {std::abs(dx),
            std::abs(dy),
            std::abs(ve) * T(ego_turn_gain),
            std::abs(vc) * T(contender_turn_gain),
            max_abs_accel(ego, ve),
            max_abs_accel(contender, vc)};
  }
  template <class T>
  std::array<RateRange<T>, 6> rate_ranges(const Point<T, 6>& x) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return {RateRange<T>{dx, dx},
            RateRange<T>{dy, dy},
            steering_rate_range(ve, T(ego_turn_gain)),
            steering_rate_range(vc, T(contender_turn_gain)),
            admissible_accel(ego, ve),
            admissible_accel(contender, vc)};
  }
  // The minimising inputs; 0 where a coefficient vanishes.
  template <class T>
  JointInputs<T> optimal_inputs(const Point<T, 6>& x, const std::array<T, 6>& p) const {
    const T ve = x.x[4], vc = x.x[5];
    return {{argmin_accel(ego, ve, p[4]), argmin_steer(ego, ve, p[2])},
            {argmin_accel(contender, vc, p[5]), argmin_steer(contender, vc, p[3])}};
  }
  // f(x, u), both vehicles' steering used. Two tan calls: the simulation's inputs are arbitrary.
  template <class T>
  std::array<T, 6> dynamics(const Point<T, 6>& x, const JointInputs<T>& u) const {
    const T ve = x.x[4], vc = x.x[5];
    const auto [dx, dy] = relative_position_rates(x);
    return {dx,
            dy,
            ve * std::tan(u.ego.steer) / T(ego.wheelbase),
            vc * std::tan(u.contender.steer) / T(contender.wheelbase),
            u.ego.accel,
            u.contender.accel};
  }
};

struct FreeEgo {
  static constexpr int dimension = 2;
  static constexpr int speed_axis = 1;  // v_E
  VehicleLimits ego;

  explicit FreeEgo(const VehicleLimits& ego_limits) : ego(ego_limits) { ego.validate("FreeEgo"); }

  template <class T>
  std::array<T, 2> dynamics(const Point<T, 2>& x, const VehicleInputs<T>& u) const {
    return {x.x[1] * std::tan(u.steer) / T(ego.wheelbase), u.accel};
  }
};

}  // namespace hjzones::systems
