// CommonRoad scenes (commonroad.hpp, road.hpp, scene.hpp) on a hand-made scene,
// data/two_lane_road.xml: the reader's fields and its refusals naming the element, the road
// geometry and the ego's lane following against positions worked out by hand, and the scene's rows
// (joint states, values, classes) against hand-computed joint coordinates of zones whose values are
// linear.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/commonroad.hpp"
#include "hjzones/road.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/scene.hpp"
#include "hjzones/zone.hpp"
#include "zone_fixtures.hpp"

namespace {

using namespace hjzones;
using test_fixtures::zone_of;

const std::string scene_path = std::string(HJZONES_TEST_DATA_DIR) + "/two_lane_road.xml";

std::string scene_text() {
  std::ifstream in(scene_path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The scene with `from` replaced once by `to`, in a file of its own.
std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = scene_text();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("hjzones_scene_" + name + ".xml")).string();
  std::ofstream(path) << text;
  return path;
}

std::string read_error(const std::string& path) {
  try {
    read_commonroad(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(CommonRoad, ReadsTheHandMadeScene) {
  const Scene s = read_commonroad(scene_path);
  EXPECT_EQ(s.benchmark_id, "ZAM_TwoLane-1_1_T-1");
  EXPECT_DOUBLE_EQ(s.time_step, 0.1);
  ASSERT_EQ(s.lanelets.size(), 4u);
  EXPECT_EQ(s.lanelets[0].successors, (std::vector<long>{3, 4}));
  EXPECT_EQ(s.lanelets[0].adjacent_left, 2);
  EXPECT_TRUE(s.lanelets[0].adjacent_left_same_direction);
  EXPECT_EQ(s.lanelets[1].adjacent_right, 1);

  const SceneObstacle* parked = s.obstacle(11);
  ASSERT_NE(parked, nullptr);
  EXPECT_TRUE(parked->is_static);
  EXPECT_EQ(parked->type, "parkedVehicle");
  for (int step : {0, 7, 1000}) {  // a static obstacle holds its pose at every step
    ASSERT_TRUE(parked->at(step));
    EXPECT_EQ(parked->at(step)->x, 60);
    EXPECT_EQ(parked->at(step)->speed, 0);
  }
  const SceneObstacle* car = s.obstacle(10);
  ASSERT_NE(car, nullptr);
  EXPECT_EQ(car->poses.size(), 4u);
  EXPECT_EQ(car->at(3)->x, 23);
  EXPECT_FALSE(car->at(4));
  EXPECT_DOUBLE_EQ(car->length, 4.5);
  const SceneObstacle* truck = s.obstacle(12);
  ASSERT_NE(truck, nullptr);
  EXPECT_EQ(truck->first_step, 1);
  EXPECT_FALSE(truck->at(0));
  EXPECT_DOUBLE_EQ(truck->length, 3.0);  // a circle of radius 1.5
  EXPECT_EQ(s.last_step(), 3);
  ASSERT_EQ(s.planning_problems.size(), 1u);
  EXPECT_EQ(s.planning_problems[0].initial.y, 0.5);
  EXPECT_EQ(s.planning_problems[0].initial.speed, 10);
}

TEST(CommonRoad, RefusesBadFilesNamingTheElement) {
  struct Case {
    std::string name, from, to, message;
  };
  const std::string second_state =
      "<time><exact>2</exact></time><velocity><exact>10</exact></velocity>";
  const std::vector<Case> cases = {
      {"speed", second_state, "<time><exact>2</exact></time>",
       "obstacle 10, trajectory state 1: <velocity> is missing"},
      {"number", second_state,
       "<time><exact>2</exact></time><velocity><exact>fast</exact></velocity>",
       "<exact> is 'fast', not a finite number"},
      {"gap", second_state, "<time><exact>5</exact></time><velocity><exact>10</exact></velocity>",
       "obstacle 10, trajectory state 1: time step 5 where 2 follows"},
      {"interval",
       "<orientation><exact>0</exact></orientation><time><exact>0</exact></"
       "time><velocity><exact>10</exact>",
       "<orientation><intervalStart>0</intervalStart><intervalEnd>1</intervalEnd></orientation>"
       "<time><exact>0</exact></time><velocity><exact>10</exact>",
       "<orientation> must hold an <exact> value"},
      {"version", "commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2018b\"",
       "commonRoadVersion is '2018b'"},
      {"bounds", "<point><x>50</x><y>1.8</y></point>", "", "lanelet 1: <leftBound> has 2 points"},
      {"duplicate", "dynamicObstacle id=\"12\"", "dynamicObstacle id=\"10\"",
       "obstacle 10: two obstacles have this id"},
      {"shape", "<circle><radius>1.5</radius></circle>", "<polygon></polygon>",
       "obstacle 12: <shape> must be a <rectangle> or a <circle>"},
      {"truncated", "</commonRoad>", "", "cannot read as XML"},
  };
  for (const Case& c : cases) {
    const std::string path = variant(c.name, c.from, c.to);
    const std::string error = read_error(path);
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
    std::remove(path.c_str());
  }
  EXPECT_NE(read_error("/nonexistent/scene.xml").find("/nonexistent/scene.xml"), std::string::npos);
}

TEST(Road, CentreLinesLanesAndFrames) {
  const Scene s = read_commonroad(scene_path);
  const Polyline centre = centre_line(s.lanelets[0]);
  ASSERT_EQ(centre.size(), 3u);
  EXPECT_EQ(centre[1][0], 50);
  EXPECT_EQ(centre[1][1], 0);
  EXPECT_TRUE(contains(s.lanelets[0], 10, 1));
  EXPECT_FALSE(contains(s.lanelets[0], 10, 2));
  EXPECT_EQ(lane_of(s, {10, 3, 0.1, 5})->id, 2);
  EXPECT_EQ(lane_of(s, {10, 1, std::numbers::pi, 5})->id, 1);  // inside one lanelet: that one
  EXPECT_EQ(lane_of(s, {50, 7, 0, 5})->id, 2);  // on no lanelet: the nearest centre line
  const Frame f = *lane_frame(s, {30, 0.7, 0.05, 5});
  EXPECT_NEAR(f.x, 30, 1e-12);
  EXPECT_NEAR(f.y, 0, 1e-12);
  EXPECT_NEAR(f.heading, 0, 1e-12);

  const PolylinePoint beyond = point_at(centre, 120);  // extrapolated along the last segment
  EXPECT_NEAR(beyond.x, 120, 1e-12);
  EXPECT_NEAR(beyond.y, 0, 1e-12);
  const PolylinePoint near = nearest_point(centre, 70, -2);
  EXPECT_NEAR(near.arc, 70, 1e-12);
  EXPECT_NEAR(near.y, 0, 1e-12);

  // At the fork the path goes straight on (lanelet 3), not into the bend (lanelet 4).
  const Polyline path = lane_path(s, s.lanelets[0], 150);
  ASSERT_EQ(path.size(), 4u);  // lanelet 3's first point repeats lanelet 1's last
  EXPECT_NEAR(path.back()[0], 200, 1e-12);
  EXPECT_NEAR(path.back()[1], 0, 1e-12);
  EXPECT_EQ(lane_path(s, s.lanelets[0], 50).size(), 3u);
}

TEST(Scene, EgoFromThePlanningProblemOrAnObstacle) {
  const Scene s = read_commonroad(scene_path);
  // No obstacle starts at the planning problem's state: it follows its lane at 10 m/s, 0.5 m
  // left of the centre line.
  const SceneEgo follow = scene_ego(s);
  EXPECT_EQ(follow.obstacle_id, 0);
  ASSERT_EQ(follow.poses.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(follow.poses[std::size_t(k)].x, 1.0 * k, 1e-12) << k;
    EXPECT_NEAR(follow.poses[std::size_t(k)].y, 0.5, 1e-12) << k;
    EXPECT_NEAR(follow.poses[std::size_t(k)].heading, 0, 1e-12) << k;
    EXPECT_EQ(follow.poses[std::size_t(k)].speed, 10) << k;
  }
  const SceneEgo truck = scene_ego(s, 12);
  EXPECT_EQ(truck.first_step, 1);
  EXPECT_EQ(truck.poses.size(), 2u);

  // A planning problem where obstacle 10 starts: obstacle 10 is the ego.
  const std::string moved = variant(
      "pp", "<planningProblem id=\"1\">\n    <initialState><position><point><x>0</x><y>0.5</y>",
      "<planningProblem id=\"1\">\n    <initialState><position><point><x>20</x><y>3.6</y>");
  EXPECT_EQ(scene_ego(read_commonroad(moved)).obstacle_id, 10);
  std::remove(moved.c_str());

  for (const auto& [id, message] :
       {std::pair{11L, "a static obstacle"}, std::pair{99L, "no obstacle has this id"}}) {
    try {
      scene_ego(s, id);
      ADD_FAILURE() << id;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// A lane change zone with V = x_R - 10 and a baseline with V = x_R - 30 on x_R in [-40, 58.5]:
// the class follows from the hand-computed x_R, and the joint states from the poses.
TEST(Scene, RowsOfALaneChangeZone) {
  const Scenario lane = parse_scenario(
      "[scenario]\nmaneuver = \"lane_change\"\n"
      "[grid.x_R]\npoints = 5\nlower = -40.0\nupper = 58.5\n[grid.y_E]\npoints = 3\n"
      "[grid.y_C]\npoints = 4\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 4\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 3\n",
      "scene lane change");
  const Zone zone(zone_of(
      lane, [](const std::vector<double>& x) { return x[0] - 10; },
      [](const std::vector<double>& x) { return x[0] - 30; }));
  const Scene s = read_commonroad(scene_path);
  const std::vector<SceneRow> rows = evaluate_scene(zone, s, scene_ego(s));
  ASSERT_EQ(rows.size(), 10u);  // obstacle 10 and 11 at steps 0-3, 12 at steps 1-2
  for (const SceneRow& r : rows) {
    // The ego is at (step, 0.5) on a lane along x: its frame is (step, 0) heading 0.
    EXPECT_NEAR(r.reference.x, r.step, 1e-12);
    EXPECT_NEAR(r.reference.y, 0, 1e-12);
    const double x_R = r.object_pose.x - r.step;
    EXPECT_NEAR(r.joint[0], x_R, 1e-12);
    EXPECT_NEAR(r.joint[1], 0.5, 1e-12);
    EXPECT_NEAR(r.joint[2], r.object_pose.y, 1e-12);
    EXPECT_NEAR(r.joint[5], 10, 1e-12);
    EXPECT_EQ(r.joint[6], r.object_pose.speed);
    const SceneClass want = x_R > 58.5  ? SceneClass::OffGrid
                            : x_R <= 10 ? SceneClass::Zone
                            : x_R <= 30 ? SceneClass::BaselineOnly
                                        : SceneClass::Neither;
    EXPECT_EQ(r.kind, want) << r.step << " " << r.object;
    EXPECT_EQ(r.off_grid_axis, want == SceneClass::OffGrid ? 0 : -1);
    if (want != SceneClass::OffGrid) {
      EXPECT_NEAR(r.value, x_R - 10, 1e-5);
      EXPECT_NEAR(r.baseline_value, x_R - 30, 1e-5);
    }
  }
  const SceneCounts c = count_classes(rows, zone.rank());
  EXPECT_EQ(c.zone, 2);           // the truck behind
  EXPECT_EQ(c.baseline_only, 4);  // the car 20 m ahead in the target lane
  EXPECT_EQ(c.neither, 2);        // the parked car at x_R 58 and 57
  EXPECT_EQ(c.off_grid, 2);       // and at 60 and 59
  EXPECT_EQ(c.off_grid_by_axis, (std::vector<std::int64_t>{2, 0, 0, 0, 0, 0, 0}));  // x_R
  EXPECT_EQ(c.steps, 4);
  EXPECT_EQ(c.objects, 3);

  // The table and a picture.
  const std::string csv = (std::filesystem::temp_directory_path() / "hjzones_scene.csv").string();
  write_scene_csv(csv, zone, s, rows);
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_NE(
      header.find(",x_R,y_E,y_C,psi_E,psi_C,v_E,v_C,value,baseline_value,class,off_grid_axis"),
      std::string::npos)
      << header;
  int lines = 0, car_ahead = 0;
  while (std::getline(in, line)) {
    ++lines;
    if (line.rfind("2,0.2,10,car,", 0) == 0) car_ahead += line.ends_with(",baseline_only,");
  }
  EXPECT_EQ(lines, 10);
  EXPECT_EQ(car_ahead, 1);
  std::remove(csv.c_str());
  const std::string png = (std::filesystem::temp_directory_path() / "hjzones_scene.png").string();
  draw_scene_step(png, zone, s, scene_ego(s), rows, 2);
  std::ifstream picture(png, std::ios::binary);
  char magic[4] = {};
  picture.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::remove(png.c_str());
  EXPECT_THROW(draw_scene_step(png, zone, s, scene_ego(s), rows, 9), std::invalid_argument);
}

// The turn starts where the ego is: the frame is the ego's pose, psi_E is 0.
TEST(Scene, RowsOfATurnZoneStartAtTheEgo) {
  const Scenario turn = parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n"
      "[grid.x_R]\npoints = 5\nlower = -30.0\nupper = 30.0\n[grid.y_R]\npoints = 4\n"
      "lower = -10.0\nupper = 10.0\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 6\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 4\n",
      "scene turn");
  const Zone zone(zone_of(turn, [](const std::vector<double>& x) { return x[1]; }));
  const Scene s = read_commonroad(scene_path);
  const std::vector<SceneRow> rows = evaluate_scene(zone, s, scene_ego(s));
  for (const SceneRow& r : rows) {
    EXPECT_EQ(r.reference.x, r.ego.x);
    EXPECT_EQ(r.reference.y, r.ego.y);
    EXPECT_EQ(r.reference.heading, r.ego.heading);
    EXPECT_NEAR(r.joint[0], r.object_pose.x - r.step, 1e-12);
    EXPECT_NEAR(r.joint[1], r.object_pose.y - 0.5, 1e-12);
    EXPECT_NEAR(r.joint[2], 0, 1e-12);
    if (r.object == 10) {  // 20 m ahead, 3.1 m left: outside both (V = 3.1, baseline 2.1)
      EXPECT_EQ(r.kind, SceneClass::Neither) << r.step;
      EXPECT_NEAR(r.value, 3.1, 1e-5);
    }
  }
}

}  // namespace
