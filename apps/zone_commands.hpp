#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flags.hpp"
#include "hjzones/compute_job.hpp"
#include "hjzones/zones.hpp"

namespace hjzones::cli {

// `hjzones compute`: the library's job (compute_job.hpp) with a progress bar, Ctrl-C and SIGTERM.
struct ComputeRequest {
  ComputeJob job;
  bool quiet = false;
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

// The main job: every *_demo scenario (lane change, turn, emergency stop), fused with baseline,
// the volume table and a picture each.
int run_zone_demo(const std::string& scenario_dir, const std::string& out_dir, int threads,
                  bool quiet);

// `hjzones compute`, `volume`, `query`, `export` and `demo`.
// `ranks`: the ranks of a distributed computation under an MPI launcher, else null.
Command add_compute_command(CLI::App& app, SlabComm* ranks);
Command add_volume_command(CLI::App& app);
Command add_query_command(CLI::App& app);
Command add_export_command(CLI::App& app);
Command add_demo_command(CLI::App& app);

}  // namespace hjzones::cli
