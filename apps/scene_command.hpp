// hjzones scene, frames and filter: a zone applied to CommonRoad traffic scenes and to
// perception frames.
#pragma once

#include <string>
#include <vector>

#include "flags.hpp"
#include "hjzones/perception.hpp"

namespace hjzones::cli {

struct SceneRequest {
  std::string zone, scenario, out = "-";
  long ego = 0;           // obstacle id; 0: the planning problem's vehicle
  double margin = 0;      // m
  std::vector<int> draw;  // steps to draw
  std::string draw_dir = ".";
  std::string format = "png";  // png | svg
  double view = 0;             // m: half-width of the pictures' view (0: the zone's box)
  int threads = 0;
};
int run_scene(const SceneRequest& req);

// hjzones frames: perception frames from a scenario with a simulated detector.
struct FramesRequest {
  std::string scenario, out;
  long ego = 0;
  DetectorOptions detector;
};
int run_frames(const FramesRequest& req);

// hjzones filter: detection recall and precision over all objects and over the zone's.
struct FilterRequest {
  std::string zone, frames;
  FilterOptions options;
};
int run_filter(const FilterRequest& req);

// `hjzones scene`, `frames` and `filter`.
Command add_scene_command(CLI::App& app);
Command add_frames_command(CLI::App& app);
Command add_filter_command(CLI::App& app);

}  // namespace hjzones::cli
