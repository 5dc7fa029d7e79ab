// The lane frame: two kinematic bicycles on a straight road, positions in the lane frame (x along
// the road, y to the left, y = 0 the centre of the ego's lane); both players minimising, speeds
// saturated at their bounds (vehicle.hpp). Used by the lane change and the emergency stop
// (maneuvers/); docs/zones.md states the models.
//
// LaneFrameEgo, state (y_E, psi_E, v_E):
//   y_E' = v_E sin psi_E,  psi_E' = v_E tan(delta_E) / d_E,  v_E' = a_E
//   H = p_y v_E sin psi_E - |p_psi v_E| tan(steer_max_E) / d_E + min_{a in A_E(v_E)} p_v a
//
// LaneFrameJoint, state (x_R, y_E, y_C, psi_E, psi_C, v_E, v_C), x_R = x_C - x_E:
//   x_R'   = v_C cos psi_C - v_E cos psi_E
//   y_E'   = v_E sin psi_E
//   y_C'   = v_C sin psi_C
//   psi_E' = v_E tan(delta_E) / d_E
//   psi_C' = v_C tan(delta_C) / d_C
//   v_E'   = a_E
//   v_C'   = a_C
//   H = p_0 (v_C cos psi_C - v_E cos psi_E) + p_1 v_E sin psi_E + p_2 v_C sin psi_C
//       - |p_3 v_E| tan(steer_max_E) / d_E - |p_4 v_C| tan(steer_max_C) / d_C
//       + min_{a in A_E(v_E)} p_5 a + min_{a in A_C(v_C)} p_6 a
//
// partial_bounds are the exact maxima over admissible inputs of |f_i(x, u)| (state-dependent,
// saturation included): tight bounds give the largest stable time step.
//
// The limits are public for reading, but set them through the constructor: it validates them
// and caches tan(steer_max) / wheelbase (the only trigonometric value the Hamiltonian needs
// that the grid's sin/cos tables do not provide). After changing a limit in place, construct
// the system anew; validate() detects a stale cache.
//
// The frame (docs/zones.md, "Frames"): a lane reference, a point on the ego lane's centre line
// and the lane's direction, is the lane frame's origin and x axis; lane_frame_joint_state and
// lane_frame_world_poses convert world poses to joint coordinates and back, and
// lane_tracking_steer steers the ego onto a lateral offset (the lane change's and the emergency
// stop's reference trajectories).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hjzones/geometry.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/free_ego.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones::systems {

// Collision level function: centre distance minus r_col (<= 0 iff the vehicles collide).
template <class T>
inline T lane_frame_collision(T x_R, T y_E, T y_C, T r_col) {
  const T dy = y_C - y_E;
  return std::sqrt(x_R * x_R + dy * dy) - r_col;
}

// The largest change of lane_frame_collision over a grid cell of spacings hx, hye, hyc centred on
// a node: over the cell x_R moves by up to hx / 2 and y_C - y_E by up to (hye + hyc) / 2.
inline double lane_frame_collision_cell_margin(double hx, double hye, double hyc) {
  return std::hypot(hx, hye + hyc) / 2;
}

struct LaneFrameEgo {
  static constexpr int dimension = 3;
  static constexpr int speed_axis = 2;  // v_E
  VehicleLimits ego;
  double ego_turn_gain;  // tan(ego.steer_max) / ego.wheelbase, cached

  LaneFrameEgo() : LaneFrameEgo(VehicleLimits{}) {}
  explicit LaneFrameEgo(const VehicleLimits& ego_limits)
      : ego(ego_limits), ego_turn_gain(ego_limits.turn_gain()) {
    validate();
  }

  // Throws std::invalid_argument for bad limits, std::logic_error for a stale cache.
  void validate() const {
    ego.validate("LaneFrameEgo ego");
    if (ego_turn_gain != ego.turn_gain())
      throw std::logic_error("LaneFrameEgo: limits changed after construction; construct anew");
  }

  template <class T>
  T hamiltonian(const Point<T, 3>& x, const std::array<T, 3>& p) const {
    const T v = x.x[2];
    return p[0] * v * x.sin[1] + min_steering_term(p[1], v, T(ego_turn_gain)) +
           min_accel_term(ego, v, p[2]);
  }
  template <class T>
  std::array<T, 3> partial_bounds(const Point<T, 3>& x) const {
    const T v = x.x[2];
    return {std::abs(v * x.sin[1]), std::abs(v) * T(ego_turn_gain), max_abs_accel(ego, v)};
  }
  // Separable (system.hpp): each axis' rate over the inputs.
  template <class T>
  std::array<RateRange<T>, 3> rate_ranges(const Point<T, 3>& x) const {
    const T v = x.x[2], dy = v * x.sin[1];
    return {RateRange<T>{dy, dy}, steering_rate_range(v, T(ego_turn_gain)),
            admissible_accel(ego, v)};
  }
  // The minimising inputs; 0 for an input whose coefficient vanishes (any value is optimal).
  template <class T>
  VehicleInputs<T> optimal_inputs(const Point<T, 3>& x, const std::array<T, 3>& p) const {
    const T v = x.x[2];
    return {argmin_accel(ego, v, p[2]), argmin_steer(ego, v, p[1])};
  }
  // f(x, u) for given inputs (not checked for admissibility; one tan call: not for the
  // solver's hot path, for simulation and tests).
  template <class T>
  std::array<T, 3> dynamics(const Point<T, 3>& x, const VehicleInputs<T>& u) const {
    const T v = x.x[2];
    return {v * x.sin[1], v * std::tan(u.steer) / T(ego.wheelbase), u.accel};
  }
};

struct LaneFrameJoint {
  static constexpr int dimension = 7;
  // The joint axes holding the ego model's axes (y_E, psi_E, v_E), in the ego model's order:
  // lifting V_E onto the joint grid is the index map joint axis ego_axes[k] <- ego axis k.
  static constexpr std::array<int, 3> ego_axes{1, 3, 5};
  static constexpr int ego_speed_axis = 5, contender_speed_axis = 6;  // v_E, v_C
  static constexpr bool ego_steers = true;                            // the ego steers freely
  static constexpr std::array<std::string_view, 7> axis_names{"x_R",   "y_E", "y_C", "psi_E",
                                                              "psi_C", "v_E", "v_C"};
  // Zone grids store (y_E, y_C, psi_E, psi_C, v_E, v_C, x_R): x_R, the longest axis, contiguous
  // (storage axis k holds joint axis storage_order[k]; see permuted_system.hpp).
  static constexpr std::array<int, 7> storage_order{1, 2, 3, 4, 5, 6, 0};
  // Axes whose rate takes no input (rate_ranges' lo == hi): their Godunov flux is upwinding.
  static constexpr std::array<bool, 7> drift_axes{true, true, true, false, false, false, false};

  VehicleLimits ego;
  VehicleLimits contender;
  double ego_turn_gain;        // tan(ego.steer_max) / ego.wheelbase, cached
  double contender_turn_gain;  // tan(contender.steer_max) / contender.wheelbase, cached

  LaneFrameJoint() : LaneFrameJoint(VehicleLimits{}, VehicleLimits{}) {}
  LaneFrameJoint(const VehicleLimits& ego_limits, const VehicleLimits& contender_limits)
      : ego(ego_limits),
        contender(contender_limits),
        ego_turn_gain(ego_limits.turn_gain()),
        contender_turn_gain(contender_limits.turn_gain()) {
    validate();
  }

  // Throws std::invalid_argument for bad limits, std::logic_error for a stale cache.
  void validate() const {
    ego.validate("LaneFrameJoint ego");
    contender.validate("LaneFrameJoint contender");
    if (ego_turn_gain != ego.turn_gain() || contender_turn_gain != contender.turn_gain())
      throw std::logic_error("LaneFrameJoint: limits changed after construction; construct anew");
  }

  template <class T>
  T hamiltonian(const Point<T, 7>& x, const std::array<T, 7>& p) const {
    const T ve = x.x[5], vc = x.x[6];
    return p[0] * (vc * x.cos[4] - ve * x.cos[3]) + p[1] * ve * x.sin[3] + p[2] * vc * x.sin[4] +
           min_steering_term(p[3], ve, T(ego_turn_gain)) +
           min_steering_term(p[4], vc, T(contender_turn_gain)) + min_accel_term(ego, ve, p[5]) +
           min_accel_term(contender, vc, p[6]);
  }
  template <class T>
  std::array<T, 7> partial_bounds(const Point<T, 7>& x) const {
    const T ve = x.x[5], vc = x.x[6];
    return {std::abs(vc * x.cos[4] - ve * x.cos[3]),
            std::abs(ve * x.sin[3]),
            std::abs(vc * x.sin[4]),
            std::abs(ve) * T(ego_turn_gain),
            std::abs(vc) * T(contender_turn_gain),
            max_abs_accel(ego, ve),
            max_abs_accel(contender, vc)};
  }
  // Separable (system.hpp): each axis' rate over the inputs.
  template <class T>
  std::array<RateRange<T>, 7> rate_ranges(const Point<T, 7>& x) const {
    const T ve = x.x[5], vc = x.x[6];
    const T dx = vc * x.cos[4] - ve * x.cos[3], dye = ve * x.sin[3], dyc = vc * x.sin[4];
    return {RateRange<T>{dx, dx},
            RateRange<T>{dye, dye},
            RateRange<T>{dyc, dyc},
            steering_rate_range(ve, T(ego_turn_gain)),
            steering_rate_range(vc, T(contender_turn_gain)),
            admissible_accel(ego, ve),
            admissible_accel(contender, vc)};
  }
  // The minimising inputs of both vehicles; 0 where a coefficient vanishes.
  template <class T>
  JointInputs<T> optimal_inputs(const Point<T, 7>& x, const std::array<T, 7>& p) const {
    const T ve = x.x[5], vc = x.x[6];
    return {{argmin_accel(ego, ve, p[5]), argmin_steer(ego, ve, p[3])},
            {argmin_accel(contender, vc, p[6]), argmin_steer(contender, vc, p[4])}};
  }
  // f(x, u) for given inputs (not checked for admissibility; two tan calls).
  template <class T>
  std::array<T, 7> dynamics(const Point<T, 7>& x, const JointInputs<T>& u) const {
    const T ve = x.x[5], vc = x.x[6];
    return {vc * x.cos[4] - ve * x.cos[3],
            ve * x.sin[3],
            vc * x.sin[4],
            ve * std::tan(u.ego.steer) / T(ego.wheelbase),
            vc * std::tan(u.contender.steer) / T(contender.wheelbase),
            u.ego.accel,
            u.contender.accel};
  }
};

// The lane frame's joint model with the ego's heading unconstrained: the lane change's and the
// emergency stop's maneuver-free baseline (the paper's "union of all dynamically feasible
// maneuvers"). The dynamics are LaneFrameJoint's; the type of its own tells the zone engine and
// the verification that psi_E is not a face there.
//
// Its value depends on y_E and y_C only through y_R = y_C - y_E: shifting both vehicles sideways
// changes neither the dynamics (no rate depends on a lateral position) nor the collision (the
// centre distance), and the baseline has no lane. So it is solved as `Reduced`, FreeEgoJoint on
// (x_R, y_R, psi_E, psi_C, v_E, v_C) with psi_E periodic over the whole circle, and lifted onto
// the zone's nodes (zone_engine.hpp): 1.8 to 7.2 times fewer points than the same solve on the
// joint grid (the shipped scenarios), and no face at the box's y_E and y_C bounds, where the
// joint-grid solve's extrapolated ghosts let the tube leak in.
struct LaneFrameFreeHeadingJoint : LaneFrameJoint {
  static constexpr int ego_heading_axis = 3;  // psi_E
  using LaneFrameJoint::LaneFrameJoint;

  using Reduced = FreeEgoJoint;
  Reduced reduced() const { return Reduced(ego, contender); }
  // Reduced coordinate j = sum_k reduction[j][k] z_k of a joint state z.
  static constexpr std::array<std::array<int, 7>, 6> reduction{{{1, 0, 0, 0, 0, 0, 0},
                                                                {0, -1, 1, 0, 0, 0, 0},
                                                                {0, 0, 0, 1, 0, 0, 0},
                                                                {0, 0, 0, 0, 1, 0, 0},
                                                                {0, 0, 0, 0, 0, 1, 0},
                                                                {0, 0, 0, 0, 0, 0, 1}}};
  // A joint state with the reduced coordinates of r: y_E = 0, y_C = y_R.
  template <class T>
  static Point<T, 7> joint_point(const Point<T, 6>& r) {
    Point<T, 7> z;
    for (int j = 0; j < 6; ++j) {
      const int k = j == 0 ? 0 : j + 1;
      z.x[k] = r.x[j], z.sin[k] = r.sin[j], z.cos[k] = r.cos[j];
    }
    z.x[1] = 0, z.sin[1] = 0, z.cos[1] = 1;
    return z;
  }
};

// The joint state (x_R, y_E, y_C, psi_E, psi_C, v_E, v_C) of two world poses in the lane frame
// of `lane`: positions along and to the left of the lane's centre line, headings relative to
// the lane's direction in [-pi, pi).
inline std::array<double, 7> lane_frame_joint_state(const Pose& ego, const Pose& contender,
                                                    const Frame& lane) {
  const std::array<double, 2> e = to_frame(lane, ego.x, ego.y);
  const std::array<double, 2> c = to_frame(lane, contender.x, contender.y);
  return {c[0] - e[0],
          e[1],
          c[1],
          wrap_angle(ego.heading - lane.heading),
          wrap_angle(contender.heading - lane.heading),
          ego.speed,
          contender.speed};
}

// The world poses of a joint state in the lane frame of `lane`. The ego's position along the
// road is not part of the state: the ego is placed at the lane reference's, and the contender
// x_R ahead of it. Headings in [-pi, pi).
inline WorldPoses lane_frame_world_poses(const std::array<double, 7>& z, const Frame& lane) {
  const std::array<double, 2> e = from_frame(lane, 0.0, z[1]);
  const std::array<double, 2> c = from_frame(lane, z[0], z[2]);
  return {{e[0], e[1], wrap_angle(lane.heading + z[3]), z[5]},
          {c[0], c[1], wrap_angle(lane.heading + z[4]), z[6]}};
}

// Steering (not yet clipped to steer_max) that takes the ego of state z = (y_E, psi_E, v_E)
// onto the line y = y_target: a reference heading psi_ref = psi_max tanh(k_y (y_target - y_E)
// / (psi_max max(v_E, v_floor))), i.e. a lateral speed of about k_y times the offset, smoothly
// saturated at psi_max, tracked at the yaw rate k_psi (psi_ref - psi_E). k_y = 1.5 1/s settles
// a lane width in about a second and a half; k_psi = 4 1/s is faster, so that the heading
// follows its reference; psi_max = 0.4 rad keeps the ego within the default psi_E axes
// (+-0.6 rad); v_floor = 1 m/s bounds the reference's gain near standstill, where the ego
// hardly moves sideways anyway.
inline double lane_tracking_steer(const VehicleLimits& ego, const std::array<double, 3>& z,
                                  double y_target) {
  constexpr double k_y = 1.5, k_psi = 4.0, psi_max = 0.4, v_floor = 1.0;
  const double v = z[2];
  const double psi_ref =
      psi_max * std::tanh(k_y * (y_target - z[0]) / (psi_max * std::max(v, v_floor)));
  if (v == 0) return 0.0;  // at standstill steering does nothing
  return std::atan(ego.wheelbase * k_psi * (psi_ref - z[1]) / v);  // psi' = v tan(delta) / d
}

}  // namespace hjzones::systems
