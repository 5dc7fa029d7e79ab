#pragma once

#include <optional>
#include <string>
#include <vector>

#include "flags.hpp"
#include "hjzones/solver_options.hpp"

namespace hjzones::cli {

struct SolveRequest {
  std::string example;
  std::vector<int> points;    // empty: the example's default
  std::vector<double> lower;  // empty: default
  std::vector<double> upper;  // empty: default; for a periodic axis the end of the period
  std::optional<double> horizon;
  std::optional<ReachMode> mode;
  SchemeOptions options;  // scheme, rk, cfl, dissipation, threads, step limit already applied
  bool quiet = false;
  std::string out;  // empty: write nothing
};

// Solves one shipped example, prints the summary, writes the value file. Returns an exit code.
int run_solve(const SolveRequest& req);
// The main job's demo: air3D and the single integrator against its analytic solution.
int run_demo(const std::string& out_dir, int threads, bool quiet);

// `hjzones solve` and `hjzones solver-demo`.
Command add_solve_command(CLI::App& app);
Command add_solver_demo_command(CLI::App& app);

}  // namespace hjzones::cli
