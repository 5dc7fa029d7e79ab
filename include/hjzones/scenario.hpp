// A zone scenario: the maneuver, both vehicles, the grid and the solver settings, read from a
// TOML file (docs/scenarios.md lists every key with its unit and default).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/maneuvers.hpp"
#include "hjzones/solver_options.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/value_margin.hpp"

namespace hjzones {

// When the ego must have completed its maneuver: by the horizon (ego value is a tube) or
// exactly at it (a set).
enum class Completion { ByHorizon, AtHorizon };

// Bounds of the sweep's K and of the stored ego snapshots (their memory grows with them).
inline constexpr int max_sweep_collision_times = 10000;
inline constexpr int max_ego_snapshots = 100000;
inline constexpr int max_ego_refinement = 64;

struct Scenario {
  std::string source;  // file name (for messages)
  std::string text;    // the scenario file's text, stored in zone files

  // The maneuver and its parameters; parse_scenario takes the horizon, the vehicle limits and
  // the grid's defaults from it (maneuvers/*.hpp), default_scenario builds them.
  ManeuverSpec maneuver;
  double horizon = maneuvers::LaneChange::default_horizon;  // s
  double collision_radius = 2.5;                            // m, r_col
  double safety_buffer = 0.0;                               // m, added to r_col
  // Sound sampling of the collision target on the joint grid: r_col is also widened by the
  // largest change of the centre distance over a grid cell (the maneuver's
  // collision_cell_margin), so that a node counts as colliding if any point of its cell does.
  bool cell_margin = true;
  // m, in [0, max_value_margin]: the zone's values are lowered by this after the computation
  // (zone = {V <= margin}): where a calibration (hjzones calibrate) found one, it makes compute
  // apply it.
  double value_margin = 0.0;
  // m per m of clearance, in [0, max_margin_per_clearance]: the margin's growth with the distance
  // between the vehicles (value_margin.hpp), lowering the zone by m(z) = value_margin +
  // value_margin_per_clearance * c(z); 0: a uniform margin.
  double value_margin_per_clearance = 0.0;
  // The same two for the baseline, from its own calibration (hjzones calibrate --dataset
  // baseline). Both unset: the zone's margin, both sets lowered alike; one set: the other is the
  // zone's value_margin, or 0 m per m.
  std::optional<double> baseline_value_margin;
  std::optional<double> baseline_value_margin_per_clearance;
  ValueMargin zone_margin() const { return {value_margin, value_margin_per_clearance}; }
  ValueMargin baseline_margin() const {
    if (!baseline_value_margin && !baseline_value_margin_per_clearance) return zone_margin();
    return {baseline_value_margin.value_or(value_margin),
            baseline_value_margin_per_clearance.value_or(0)};
  }
  Completion completion = Completion::ByHorizon;

  systems::VehicleLimits ego, contender;

  // Joint grid, in the order of the maneuver's joint model (joint_axis_names); the periodic
  // axis spans [-pi, pi), the speed axes [speed_min, speed_max] of their vehicle.
  std::vector<Axis> axes;

  // scheme, rk_order, cfl, dissipation, boundary, bounded, threads, step_limit (each solve's
  // horizon, mode and snapshot times are set by the zone computation from `horizon`). Zones
  // default to no inflow through a box face and bounded stages (boundary.hpp, stage_kernel.hpp):
  // with extrapolated ghosts the values fed on each other at the box's corners, and ENO2
  // undershot the target's minimum, so values fell far below any distance (to -40,814 m on the
  // lane change demo's baseline) and the zone held states only the numerics had lowered.
  SchemeOptions solver{.boundary = Boundary::Constant, .bounded = true};
  int sweep_collision_times = 10;  // K of --method sweep
  int ego_snapshots = 200;         // stored ego-value snapshots, interpolated in time
  // The ego value's grid divides each interval of the joint grid's ego axes into this many; a
  // joint node takes the minimum over its cell (the maneuver's feasible set is thin in
  // (psi_E, v_E), and values sampled only at the joint nodes lose most of it).
  int ego_refinement = 4;

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
  // The collision radius the zone computation uses: r_col + safety_buffer, plus the cell
  // margin when it is on. Verification tests collisions at r_col (plus the buffer on request).
  double zone_collision_radius() const;
};

// The scenario a file with only `[scenario] maneuver = ...` describes: the maneuver's default
// parameters, horizon, vehicle limits, dissipation and grid (mirrored for a right-hand maneuver).
Scenario default_scenario(const ManeuverSpec& maneuver);
// The joint axes whose bounds are model limits (the speeds), by name.
std::vector<std::string> speed_axis_names(const Scenario& s);

// Parses a scenario; errors name the file, line and key ("lane.toml:12: key 'grid.x_R.points':
// must be >= 3, got 1"). Unknown keys are errors too.
Scenario parse_scenario(const std::string& text, const std::string& source);
Scenario load_scenario(const std::string& path);

// The scenario text `text` (parsed as from `source`) with its [collision] margins set to these:
// value_margin, baseline_value_margin and, where not 0 or already written,
// value_margin_per_clearance and baseline_value_margin_per_clearance. The value on a key's line
// replaced, comments and layout kept; a key it lacks added under the [collision] header (a table
// it lacks, at the end).
// A text where that cannot be done line by line (an inline or dotted [collision] table) is
// written out again by toml++, without its comments. Either way the result is checked to parse
// with these margins and the same maneuver, horizon and grid (std::logic_error otherwise).
std::string with_value_margins(const std::string& text, const std::string& source,
                               const ValueMargin& zone, const ValueMargin& baseline);

}  // namespace hjzones
