// Perception metrics (perception.hpp): matching and the subsets' recall and precision against
// counts worked out by hand, the frames file's round trip and refusals, and the simulated
// detector's statistics (miss rate, noise) against the rates it was given.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/commonroad.hpp"
#include "hjzones/perception.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/scene.hpp"
#include "hjzones/zone.hpp"
#include "zone_fixtures.hpp"

namespace {

using namespace hjzones;
using test_fixtures::zone_of;

std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("hjzones_perception_" + name)).string();
}

// A turn zone (the frame is the ego's pose) with V = x_R - 10 and a baseline V = x_R - 20, on
// x_R in [-30, 40]: along the x axis an object is in the zone up to 10 m ahead, in the baseline
// up to 20 m, off the grid beyond 40 m.
Zone linear_turn_zone() {
  const Scenario turn = parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n"
      "[grid.x_R]\npoints = 8\nlower = -30.0\nupper = 40.0\n[grid.y_R]\npoints = 3\n"
      "lower = -10.0\nupper = 10.0\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 4\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 3\n",
      "perception turn");
  return Zone(zone_of(
      turn, [](const std::vector<double>& x) { return x[0] - 10; },
      [](const std::vector<double>& x) { return x[0] - 20; }));
}

Pose ahead(double x, double y = 0) {
  return {x, y, 0, 5};
}

TEST(Perception, RecallAndPrecisionPerSubset) {
  PerceptionFrame f;
  f.ego = {0, 0, 0, 5};
  f.objects = {{1, ahead(5)}, {2, ahead(15)}, {3, ahead(35)}, {4, ahead(60)}, {5, ahead(8, 1)}};
  f.detections = {
      {0, ahead(5.5)},    // object 1
      {1, ahead(5.2)},    // nearer to object 1: takes it; the first one is left over
      {2, ahead(34)},     // object 3
      {3, ahead(3, -1)},  // a false alarm in the zone
      {4, ahead(18, 5)},  // a false alarm in the baseline only
      {5, ahead(61.5)},   // object 4, off the grid
  };
  // Object 2 (baseline) and object 5 (zone) are missed; detection 0 (at 5.5, in the zone) is a
  // false alarm: object 1 is taken by the nearer detection 1.
  const FramesFile file{"hand-made", "hand-made", {f}};
  const PerceptionMetrics m = evaluate_perception(linear_turn_zone(), file, {2.0, 30, 0, 1});
  EXPECT_EQ(m.all.objects, 5);
  EXPECT_EQ(m.all.matched, 3);       // 1, 3, 4
  EXPECT_EQ(m.all.false_alarms, 3);  // detections 0, 3, 4
  EXPECT_EQ(m.zone.objects, 2);      // 1 and 5 (x_R <= 10)
  EXPECT_EQ(m.zone.matched, 1);
  EXPECT_EQ(m.zone.false_alarms, 2);  // detections 0 and 3
  EXPECT_DOUBLE_EQ(m.zone.recall(), 0.5);
  EXPECT_DOUBLE_EQ(m.zone.precision(), 1.0 / 3);
  EXPECT_EQ(m.baseline.objects, 3);  // 1, 2, 5
  EXPECT_EQ(m.baseline.false_alarms, 3);
  EXPECT_EQ(m.radius.objects, 3);  // within 30 m: 1, 2, 5
  EXPECT_EQ(m.off_grid, 1);        // object 4
  EXPECT_NEAR(m.all.recall(), 0.6, 1e-15);
  EXPECT_DOUBLE_EQ(m.all.precision(), 0.5);
  EXPECT_TRUE(std::isnan(DetectionCounts{}.recall()));
}

TEST(Perception, FramesFileRoundTripAndRefusals) {
  PerceptionFrame f;
  f.step = 3, f.time = 0.3, f.ego = {1, 2, 0.5, 7}, f.lane = Frame{1, 1.5, 0.4};
  f.objects = {{17, {5, 6, -1, 3}}};
  f.detections = {{0, {5.1, 6.2, -0.9, 3.3}}, {1, {40, 2, 2, 0}}};
  PerceptionFrame g;  // no lane, nothing seen
  g.step = 4, g.time = 0.4, g.ego = {2, 2, 0.5, 7};
  const FramesFile file{"a test", "by hand", {f, g}};
  const std::string path = temp("frames.jsonl");
  write_frames(path, file);
  const FramesFile back = read_frames(path);
  EXPECT_EQ(back.source, "a test");
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(back.frames[0].objects[0].id, 17);
  EXPECT_EQ(back.frames[0].detections[1].pose.x, 40);
  EXPECT_EQ(back.frames[0].lane->heading, 0.4);
  EXPECT_FALSE(back.frames[1].lane);
  EXPECT_EQ(back.frames[1].ego.x, 2);

  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  auto refused = [&](const std::string& line2, const std::string& message) {
    std::ofstream(path) << header << "\n" << line2 << "\n";
    try {
      read_frames(path);
      ADD_FAILURE() << "accepted: " << line2;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ":2: " + message), std::string::npos) << e.what();
    }
  };
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string s = first;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  refused(edit("\"speed\":7", "\"velocity\":7"), "ego.speed: is missing");
  refused(edit("\"x\":5.1", "\"x\":\"5.1\""), "detections[0].x: must be a number");
  refused(edit("\"id\":17", "\"id\":null"), "objects[0].id: must be a number");
  refused(first.substr(0, first.size() / 2), "not JSON");
  std::ofstream(path) << "{\"format\": \"other\"}\n";
  EXPECT_THROW(read_frames(path), std::runtime_error);
  std::remove(path.c_str());
}

TEST(Perception, TheFrameNeedsALaneForALaneFrameZone) {
  const Scenario lane = parse_scenario(
      "[scenario]\nmaneuver = \"lane_change\"\n[grid.x_R]\npoints = 4\n[grid.y_E]\npoints = 3\n"
      "[grid.y_C]\npoints = 4\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 4\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 3\n",
      "perception lane change");
  const Zone zone(zone_of(lane, [](const std::vector<double>& x) { return x[0]; }));
  PerceptionFrame f;
  f.step = 7;
  const FramesFile file{"", "", {f}};
  EXPECT_THROW(evaluate_perception(zone, file), std::runtime_error);
}

// A scene of many obstacles up to 265 m from the ego, 5 m apart along x and 20 m across: the
// detector's misses follow its miss law, its noise its standard deviations, and a seed repeats it.
TEST(Perception, SimulatedDetectorStatistics) {
  Scene scene;
  scene.path = "generated";
  for (int i = 0; i < 400; ++i) {
    SceneObstacle o;
    o.id = i + 1, o.type = "car", o.length = 4, o.width = 2;
    for (int k = 0; k < 5; ++k) o.poses.push_back({5.0 * (i % 40), 20.0 * (i / 40), 0, 10});
    scene.obstacles.push_back(o);
  }
  SceneEgo ego;
  ego.poses.assign(5, Pose{0, 0, 0, 10});
  DetectorOptions o;
  o.miss_rate = 0.2, o.range = 200, o.false_alarms = 0, o.position_noise = 0.5;
  const FramesFile file = simulate_frames(scene, ego, o);
  double expected_misses = 0, sum2 = 0;
  std::int64_t detected = 0;
  for (const PerceptionFrame& f : file.frames)
    for (const PerceivedObject& g : f.objects)
      expected_misses +=
          o.miss_rate + (1 - o.miss_rate) * std::min(std::hypot(g.pose.x, g.pose.y) / o.range, 1.0);
  for (const PerceptionFrame& f : file.frames)
    for (const PerceivedObject& d : f.detections) {
      ++detected;
      // Noise against the nearest ground truth, 5 noise deviations or more away from the others.
      const double gx = 5 * std::round(d.pose.x / 5), gy = 20 * std::round(d.pose.y / 20);
      sum2 += (d.pose.x - gx) * (d.pose.x - gx) + (d.pose.y - gy) * (d.pose.y - gy);
    }
  const double misses = 2000.0 - double(detected);
  EXPECT_NEAR(misses, expected_misses, 4 * std::sqrt(2000 * 0.25));  // 4 binomial sigmas
  // The sample deviation of some 1,000 detections' 2,000 coordinates: within 10 % (6 sigmas).
  EXPECT_NEAR(std::sqrt(sum2 / double(detected) / 2), 0.5, 0.05);

  o.miss_rate = 0, o.position_noise = 0, o.heading_noise = 0, o.speed_noise = 0, o.range = 1e9;
  const FramesFile exact = simulate_frames(scene, ego, o);
  for (const PerceptionFrame& f : exact.frames) {
    ASSERT_EQ(f.detections.size(), f.objects.size());
    for (std::size_t i = 0; i < f.objects.size(); ++i)
      EXPECT_EQ(f.detections[i].pose.x, f.objects[i].pose.x);
  }
  o.false_alarms = 3;
  const FramesFile a = simulate_frames(scene, ego, o), b = simulate_frames(scene, ego, o);
  o.seed = 2;
  const FramesFile c = simulate_frames(scene, ego, o);
  EXPECT_EQ(a.frames[4].detections.back().pose.x, b.frames[4].detections.back().pose.x);
  EXPECT_NE(a.frames[4].detections.back().pose.x, c.frames[4].detections.back().pose.x);
  o.miss_rate = 1.5;
  EXPECT_THROW(simulate_frames(scene, ego, o), std::invalid_argument);
}

}  // namespace
