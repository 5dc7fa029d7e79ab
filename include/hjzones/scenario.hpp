// A zone scenario: the maneuver, both vehicles, the grid and the solver settings, read from a
// TOML file (docs/scenarios.md lists every key with its unit and default).
#pragma once

#include <string>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/solver_options.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones {

enum class Maneuver { LaneChange, Turn };
// When the ego must have completed its maneuver: by the horizon (ego value is a tube) or
// exactly at it (a set).
enum class Completion { ByHorizon, AtHorizon };

// Bounds of the sweep's K and of the stored ego snapshots (their memory grows with them).
inline constexpr int max_sweep_collision_times = 10000;
inline constexpr int max_ego_snapshots = 100000;

struct Scenario {
  std::string source;  // file name (for messages)
  std::string text;    // the scenario file's text, stored in zone files

  Maneuver maneuver = Maneuver::LaneChange;
  double horizon = 3.0;           // s
  double collision_radius = 2.5;  // m, r_col
  double safety_buffer = 0.0;     // m, added to r_col
  Completion completion = Completion::ByHorizon;

  // Lane change: target lane centre and accepted lateral error.
  double target_lane = 3.6;     // m, y_des
  double lane_tolerance = 0.8;  // m, dy
  // Turn: rail radius, target heading (its sign gives the turn direction).
  double rail_radius = 20.0;                   // m
  double target_heading = 1.5707963267948966;  // rad, psi_des

  systems::VehicleLimits ego, contender;

  // Joint grid, in the order of the joint model:
  //   lane change: x_R, y_E, y_C, psi_E, psi_C, v_E, v_C
  //   turn:        x_R, y_R, psi_E, psi_C, v_E, v_C
  // psi_C is periodic on [-pi, pi); the speed axes span [speed_min, speed_max] of their vehicle.
  std::vector<Axis> axes;

  // scheme, rk_order, cfl, dissipation, threads, step_limit (each solve's horizon, mode and
  // snapshot times are set by the zone computation from `horizon`).
  SchemeOptions solver;
  int sweep_collision_times = 10;  // K of --method sweep
  int ego_snapshots = 200;         // stored ego-value snapshots, interpolated in time

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
};

// Names of the joint axes of a maneuver, in grid order.
const std::vector<std::string>& joint_axis_names(Maneuver m);

// Parses a scenario; errors name the file, line and key ("lane.toml:12: key 'grid.x_R.points':
// must be >= 3, got 1"). Unknown keys are errors too.
Scenario parse_scenario(const std::string& text, const std::string& source);
Scenario load_scenario(const std::string& path);

}  // namespace hjzones
