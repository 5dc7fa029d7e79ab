#pragma once

#include <string>
#include <vector>

#include "flags.hpp"

namespace hjzones::cli {

// `hjzones bench`: time steps of the fused zone solve of a scenario on scaled grids.
struct BenchRequest {
  std::string scenario;
  std::vector<double> fractions = {0.125, 0.25, 0.5, 1.0};  // of the scenario's grid points
  std::vector<int> threads = {1, 2};
  std::vector<std::string> accuracies = {"medium", "high"};
  // Numerical Hamiltonians (godunov|global|local); empty: the scenario's. With godunov and a
  // Lax-Friedrichs one, a second table gives their ratio of time per step.
  std::vector<std::string> dissipations;
  int steps = 5;         // joint steps timed per row (the first is not counted)
  double cache_mib = 0;  // last-level cache for the traffic model; 0: the system's
  std::string plot;      // PNG/SVG: time per step against grid points
};

int run_bench(const BenchRequest& req);

Command add_bench_command(CLI::App& app);

}  // namespace hjzones::cli
