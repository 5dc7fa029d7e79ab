// What a maneuver declares. A maneuver is the ego's task during the horizon (change lane, turn,
// stop); its zone holds the joint states from which the ego can still complete the task and the
// contender can still collide with it. Each maneuver is one header under hjzones/maneuvers/,
// listed once in hjzones/maneuvers.hpp; a maneuver type M provides
//
//   static constexpr std::string_view name;    // scenario.maneuver and its TOML table, e.g.
//                                              // "lane_change"
//   static constexpr std::string_view title;   // for people: "lane change"
//   using Joint;                               // the joint model it runs on (systems/), which
//                                              // declares ego_axes, axis_names, storage_order
//   static constexpr double default_horizon;   // s
//   static systems::VehicleLimits default_limits();           // both vehicles
//   static constexpr Dissipation default_dissipation;         // the [solver] table's default
//   static constexpr std::array<Parameter<M>, P> parameters;  // its TOML table's keys
//   static constexpr std::array<AxisDefault, NJ> axes;        // default joint grid, joint order
//   bool mirrored() const;      // a right-hand maneuver: the lateral axes' defaults mirror
//   std::optional<ParameterProblem> check(const systems::VehicleLimits& ego) const;
//                               // what the parameters cannot be with this ego (or nothing)
//   Model model(const systems::VehicleLimits& ego, const systems::VehicleLimits& contender,
//               double r_col) const;
//   std::array<double, NJ> joint_state(const Pose& ego, const Pose& contender,
//                                      const Frame& reference) const;
//   WorldPoses world_poses(const std::array<double, NJ>& joint, const Frame& reference) const;
//                               // world poses (geometry.hpp) to joint coordinates and back; the
//                               // reference is the maneuver's frame in the world (the lane, the
//                               // rail's start; docs/zones.md, "Frames")
//   static constexpr FrameReference frame_reference;  // where that frame lies in a traffic
//                                                     // scene (geometry.hpp)
//   EgoTrajectory<NE> reference_trajectory(const systems::VehicleLimits& ego,
//                                          const std::array<double, NE>& start, double horizon,
//                                          ...) const;
//                               // the ego's fixed trajectory that completes the maneuver (the
//                               // paper's Table I protocol), integrated by simulate_ego; the
//                               // trailing parameters (speed profile, braking) are the
//                               // maneuver's own, with defaults
//   static double collision_cell_margin(const std::vector<Axis>& grid);
//                               // the largest change of G_col over a cell of the joint grid
//                               // (joint order), added to r_col with [collision] cell_margin
//   static constexpr std::string_view profile_name;   // the trailing parameter's name
//   std::vector<double> default_profiles(const systems::VehicleLimits& ego) const;
//                               // its values for the protocol's runs (verification.hpp)
//
// and its Model (what the zone engine runs):
//   Ego ego; Joint joint;                      systems (system.hpp)
//   double r_col;                              the collision radius (m), buffer included
//   template <class T> T completion(const Point<T, NE>&) const;  G_E, <= 0 iff the task is done
//   template <class T> T collision(const Point<T, NJ>&) const;   G_col, <= 0 iff they collide
// and optionally
//   template <class T> T constraint(const Point<T, NE>&) const;  c, > 0 where the ego breaks
//                                              the task before completing it (reach-avoid on
//                                              the ego's value V_E)
//   bool path_constrained() const; template <class T> T path_constraint(const Point<T, NE>&)
//                                              const;  p, > 0 where the ego breaks the task,
//                                              held from the start until the collision or the
//                                              completion, whichever is later (reach-avoid on
//                                              V_E and on the joint solve)
//   Free free_joint;                           the baseline's model where the maneuver also
//                                              constrains the joint model or its box (the
//                                              turn's rail, the lane frame's heading range):
//                                              the same axes, the ego free, its heading axis
//                                              Free::ego_heading_axis periodic on its own grid;
//                                              with it, where the maneuver's reference
//                                              trajectories are not the free ego's (the rail),
//                                              std::array<double, K> free_steerings() const:
//                                              the ego's steering angles (rad) in the protocol
//                                              on the baseline, each at every profile (then the
//                                              ego's acceleration)
// and, besides check(), optionally
//   std::optional<ParameterProblem> check_grid(const std::vector<Axis>& joint_axes) const;
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "hjzones/solver_options.hpp"

namespace hjzones {

// How a joint axis is bounded: by the scenario (Free), periodic on [-pi, pi), or by a vehicle's
// speed limits [speed_min, speed_max] (model limits, not a modelling box).
enum class AxisRole { Free, Periodic, EgoSpeed, ContenderSpeed };

struct AxisDefault {
  std::string_view name;
  std::string_view unit;
  double lower, upper;  // ignored for the speed and periodic roles
  int points;
  AxisRole role = AxisRole::Free;
  bool lateral = false;  // mirrored (bounds negated and swapped) for a right-hand maneuver
};

// A number of a maneuver's TOML table: key, the member it sets, and its constraint as text (for
// messages) and as a predicate (false for NaN).
template <class M>
struct Parameter {
  std::string_view key;
  double M::*member;
  std::string_view field;  // the member's name, for Scenario::validate's messages
  std::string_view constraint;
  bool (*ok)(double);
};

// A parameter that the vehicles rule out: the TOML key and why.
struct ParameterProblem {
  std::string_view key;
  std::string message;
};

namespace constraints {
inline bool finite(double v) {
  return std::isfinite(v);
}
inline bool positive(double v) {
  return std::isfinite(v) && v > 0;
}
inline bool non_negative(double v) {
  return std::isfinite(v) && v >= 0;
}
}  // namespace constraints

// Whether axes[k] of every alternative names the joint model's axis k, at compile time.
template <class Joint, std::size_t N>
constexpr bool names_match(const std::array<AxisDefault, N>& axes) {
  if (N != std::size_t(Joint::dimension)) return false;
  for (std::size_t k = 0; k < N; ++k)
    if (axes[k].name != Joint::axis_names[k]) return false;
  return true;
}

}  // namespace hjzones
