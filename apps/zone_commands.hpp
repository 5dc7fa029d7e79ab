#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hjzones/zones.hpp"

namespace hjzones::cli {

struct ComputeRequest {
  std::string scenario;
  ConvolutionMethod method = ConvolutionMethod::Fused;
  bool baseline = false;
  std::optional<int> threads;          // default: the scenario's
  std::optional<int> collision_times;  // K of the sweep; default: the scenario's
  std::optional<double> step_limit;    // default: the scenario's
  std::string accuracy;                // a preset replacing the scenario's scheme, RK order and CFL
  bool quiet = false;
  bool warn_boundary = true;      // warn where the zone or baseline touches a face of the box
  double checkpoint_every = 300;  // s of wall time between checkpoints; 0: only on Ctrl-C
  bool resume = false;            // continue from OUT.checkpoint
  std::string out;
};

int run_compute(const ComputeRequest& req);
int run_volume(const std::vector<std::string>& files);

struct QueryRequest {
  std::string zone, states, out = "-", dataset = "zone";  // dataset: zone | baseline | both
  double margin = 0;
  int threads = 0;
};
int run_query(const QueryRequest& req);

struct ExportRequest {
  std::string zone, out;
  int bits = 16;
  double scale = 1.0;        // m
  double max_growth = 0.01;  // QuantiseOptions::max_growth
};
int run_export(const ExportRequest& req);
// Removes the PATH.tmp an interrupted write left next to each of `paths`, saying so on stderr.
void remove_stale_temporaries(const std::vector<std::string>& paths);

// Each line of a library report, indented under the command's heading.
std::string indented(const std::string& report);
// The main job: every *_demo scenario (lane change, turn, emergency stop), fused with baseline,
// the volume table and a picture each.
int run_zone_demo(const std::string& scenario_dir, const std::string& out_dir, int threads,
                  bool quiet);

}  // namespace hjzones::cli
