#pragma once

#include <string>
#include <vector>

#include "flags.hpp"

namespace hjzones::cli {

struct PlotRequest {
  std::string file;
  std::vector<std::string> axes;  // two axis names
  std::vector<std::string> at;    // NAME=VALUE for every other axis
  std::string out;
};

// Draws a 2D slice of a value file's `value` (filled) and `baseline` (outlined, if present).
int run_plot(const PlotRequest& req);

Command add_plot_command(CLI::App& app);

}  // namespace hjzones::cli
