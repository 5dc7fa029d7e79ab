// hjzones scene: a zone's verdicts on a CommonRoad traffic scene.
#pragma once

#include <string>
#include <vector>

namespace hjzones::cli {

struct SceneRequest {
  std::string zone, scenario, out = "-";
  long ego = 0;           // obstacle id; 0: the planning problem's vehicle
  double margin = 0;      // m
  std::vector<int> draw;  // steps to draw
  std::string draw_dir = ".";
  std::string format = "png";  // png | svg
  int threads = 0;
};
int run_scene(const SceneRequest& req);

}  // namespace hjzones::cli
