// A zone applied to a recorded traffic scene: at every time step, for every other obstacle, the
// joint state in the maneuver's frame and the zone's verdict, as if the ego began the maneuver
// at that step ("which objects are safety-critical if the ego turns now?").
//
// The maneuver's reference frame at a step is where its FrameReference puts it (world.hpp): the
// ego lane's centre line nearest the ego (lane change, emergency stop) or the ego's pose (turn).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hjzones/commonroad.hpp"
#include "hjzones/geometry.hpp"
#include "hjzones/zone.hpp"

namespace hjzones {

// The ego's poses over the scene: poses[k] at time step first_step + k.
struct SceneEgo {
  long obstacle_id = 0;     // the obstacle that is the ego (0: the planning problem's vehicle)
  std::string description;  // for people: where the ego's trajectory comes from
  double length = 4.5, width = 1.8;  // m; the planning problem's vehicle: a mid-size car
  int first_step = 0;
  std::vector<Pose> poses;
};

// The ego of a scene. `obstacle_id` > 0: that dynamic obstacle's recorded trajectory. 0: the
// first planning problem's vehicle: the dynamic obstacle that starts at its initial state (within
// 0.1 m, at the same step) if there is one; otherwise the planning problem's initial state, then
// a vehicle that follows its lane's centre line (lane_path) at the initial speed, keeping its
// initial lateral offset, to the scene's last step. Throws std::runtime_error naming the scene
// for an unknown or static obstacle, or a scene without planning problems.
SceneEgo scene_ego(const Scene& scene, long obstacle_id = 0);

// An object's class at a step: in the zone; in the baseline zone only; in neither; or outside the
// zone's modelled box (off the grid, speed axes included).
enum class SceneClass : std::uint8_t { Zone, BaselineOnly, Neither, OffGrid };
std::string_view to_string(SceneClass c);  // "zone", "baseline_only", "neither", "off_grid"

struct SceneRow {
  int step = 0;
  long object = 0;
  Pose ego{}, object_pose{};
  Frame reference{};                     // the maneuver's frame at this step
  std::vector<double> joint;             // the zone's axes, in its order
  double value = 0, baseline_value = 0;  // NaN off the grid; baseline NaN without a baseline
  SceneClass kind = SceneClass::OffGrid;
  int off_grid_axis = -1;  // off the grid: the first axis outside the box (Zone::off_grid_axis)
};

struct SceneOptions {
  long ego = 0;       // the ego's obstacle id (0: the planning problem's vehicle)
  double margin = 0;  // m, finite: inside if V <= margin
  int threads = 0;    // 0..max_threads (0: all cores), for the batch query; the rows do not
                      // depend on it
  // Throws std::invalid_argument naming the field of a value out of its range.
  void validate() const;
};

// Every (step, object) pair of the steps at which the ego is on record, in step then object-id
// order. Throws std::runtime_error for a lane-frame maneuver on a scene without lanelets.
std::vector<SceneRow> evaluate_scene(const Zone& zone, const Scene& scene, const SceneEgo& ego,
                                     const SceneOptions& options = {});

// Counts of each class over all rows.
struct SceneCounts {
  std::int64_t rows = 0, zone = 0, baseline_only = 0, neither = 0, off_grid = 0;
  int steps = 0, objects = 0;                  // distinct steps and objects among the rows
  std::vector<std::int64_t> off_grid_by_axis;  // per zone axis: rows off the grid along it
};
SceneCounts count_classes(const std::vector<SceneRow>& rows, int rank);

// The rows as CSV ("-": standard output; otherwise OUT.tmp renamed): step, time, object, the
// object's and the ego's poses, the frame, the joint coordinates, value, baseline_value, class
// and off_grid_axis (the axis's name, empty on the grid).
void write_scene_csv(const std::string& path, const Zone& zone, const Scene& scene,
                     const std::vector<SceneRow>& rows);

// A top view of one step (PNG or SVG by extension): the lanelets, the ego, the objects coloured by
// class, and the zone's modelled box of relative positions drawn in the maneuver's frame. The
// view holds the box, or with `view` > 0 the square of half-width `view` (m) around the ego.
void draw_scene_step(const std::string& path, const Zone& zone, const Scene& scene,
                     const SceneEgo& ego, const std::vector<SceneRow>& rows, int step,
                     double view = 0);
// A `view` draw_scene_step can show: 0, or a half-width in [0.5, 1e5] m (a smaller one shows less
// than a vehicle, a larger one draws every vehicle smaller than a pixel, a blank picture). Throws
// std::invalid_argument naming `what`.
void check_scene_view(double view, std::string_view what);

}  // namespace hjzones
