// A CommonRoad traffic scenario (XML, format version 2020a) as the zone queries need it: the
// road's lanelets, the obstacles' poses at every time step, and the planning problems' initial
// states. World frame as in world.hpp (x east, y north, headings counter-clockwise from x, rad);
// an obstacle's position is the centre of its shape, as CommonRoad defines it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hjzones/geometry.hpp"

namespace hjzones {

using Polyline = std::vector<std::array<double, 2>>;

// A lanelet: its left and right bounds in driving direction, and its neighbours by id (0: none).
struct Lanelet {
  long id = 0;
  Polyline left, right;
  std::vector<long> successors, predecessors;
  long adjacent_left = 0, adjacent_right = 0;
  bool adjacent_left_same_direction = false, adjacent_right_same_direction = false;
};

// A dynamic or static obstacle: poses[k] is its pose at time step first_step + k. A static one
// has a single pose, speed 0, that holds at every step.
struct SceneObstacle {
  long id = 0;
  std::string type;  // CommonRoad's obstacle type: "car", "truck", "parkedVehicle", ...
  bool is_static = false;
  double length = 0, width = 0;  // m, the shape's extent along and across the heading
  int first_step = 0;
  std::vector<Pose> poses;

  // The pose at time step `step`, if the obstacle is on record then.
  std::optional<Pose> at(int step) const;
};

struct PlanningProblem {
  long id = 0;
  int step = 0;  // the initial state's time step
  Pose initial{};
};

struct Scene {
  std::string path;
  std::string benchmark_id;  // the file's benchmarkID
  double time_step = 0.1;    // s
  std::vector<Lanelet> lanelets;
  std::vector<SceneObstacle> obstacles;
  std::vector<PlanningProblem> planning_problems;

  // The last time step any dynamic obstacle is on record at (0 if none).
  int last_step() const;
  const SceneObstacle* obstacle(long id) const;  // nullptr if there is none with this id
};

// Reads a CommonRoad XML file. Throws std::runtime_error naming the file and the element (an
// obstacle's id, a state's index, the missing or bad field) for a file that cannot be read, is
// not CommonRoad 2020a, or holds a state that is not exact (an interval or a shape where a number
// or a point belongs).
Scene read_commonroad(const std::string& path);

}  // namespace hjzones
