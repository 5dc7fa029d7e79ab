// The two maneuvers of the paper as zone models (see detail/zone_engine.hpp for the interface).
#pragma once

#include <array>
#include <cmath>

#include "hjzones/scenario.hpp"
#include "hjzones/systems/lane_change.hpp"
#include "hjzones/systems/turn.hpp"

namespace hjzones {

// Lane change: joint (x_R, y_E, y_C, psi_E, psi_C, v_E, v_C), ego (y_E, psi_E, v_E).
struct LaneChangeModel {
  systems::EgoLaneChange ego;
  systems::JointLaneChange joint;
  double y_des, dy, r_col;
  static constexpr std::array<int, 3> ego_axes = systems::JointLaneChange::ego_axes;
  // Stored as (y_E, y_C, psi_E, psi_C, v_E, v_C, x_R): x_R, the longest axis, contiguous.
  static constexpr std::array<int, 7> storage_order = {1, 2, 3, 4, 5, 6, 0};

  explicit LaneChangeModel(const Scenario& s)
      : ego(s.ego),
        joint(s.ego, s.contender),
        y_des(s.target_lane),
        dy(s.lane_tolerance),
        r_col(s.collision_radius + s.safety_buffer) {}
  template <class T>
  T completion(const Point<T, 3>& z) const {
    return systems::lane_change_completion(z.x[0], T(y_des), T(dy));
  }
  template <class T>
  T collision(const Point<T, 7>& z) const {
    return systems::lane_change_collision(z.x[0], z.x[1], z.x[2], T(r_col));
  }
};

// 90-degree turn on a rail: joint (x_R, y_R, psi_E, psi_C, v_E, v_C), ego (psi_E, v_E).
struct TurnModel {
  systems::EgoRail ego;
  systems::JointTurn joint;
  double psi_des, r_col;
  static constexpr std::array<int, 2> ego_axes = systems::JointTurn::ego_axes;
  // Stored as (y_R, psi_E, psi_C, v_E, v_C, x_R): x_R contiguous.
  static constexpr std::array<int, 6> storage_order = {1, 2, 3, 4, 5, 0};

  explicit TurnModel(const Scenario& s)
      : ego(s.ego, s.rail_radius, s.target_heading < 0 ? -1 : 1),
        joint(s.ego, s.contender, s.rail_radius, s.target_heading < 0 ? -1 : 1),
        psi_des(s.target_heading),
        r_col(s.collision_radius + s.safety_buffer) {}
  // G_E in metres of rail arc, R sign(psi_des) (psi_des - psi_E): the same zero sub-level set
  // as zones.md's radians, on the scale of G_col, so that max(V_E, G_col) has no plateau of
  // a fraction of a metre that the grid's dissipation would erode (on the demo grid it halved
  // the zone even where the turn was already complete).
  template <class T>
  T completion(const Point<T, 2>& z) const {
    return T(ego.radius) * systems::turn_completion(z.x[0], T(psi_des));
  }
  template <class T>
  T collision(const Point<T, 6>& z) const {
    return systems::turn_collision(z.x[0], z.x[1], T(r_col));
  }
};

}  // namespace hjzones
