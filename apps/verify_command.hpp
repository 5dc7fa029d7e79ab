#pragma once

#include <string>

#include "flags.hpp"
#include "hjzones/calibration.hpp"
#include "hjzones/verification.hpp"

namespace hjzones::cli {

struct VerifyRequest {
  std::string zone, dataset = "zone", csv, plot_dir;
  VerifyOptions options;
  bool resume = false;  // keep the finished trials of the --csv file of an interrupted run
  bool quiet = false;
};
int run_verify(const VerifyRequest& req);

struct FalsifyRequest {
  std::string zone, dataset = "zone", csv, counterexamples, paths, plot_dir;
  FalsifyOptions options;
  int plot_count = 12;  // pictures of the counterexamples of largest zone value
  bool quiet = false;
};
int run_falsify(const FalsifyRequest& req);

struct CalibrateRequest {
  std::string zone, out;
  CalibrationOptions options;
  bool resume = false;  // continue from OUT.rounds.csv
  bool quiet = false;
};
int run_calibrate(const CalibrateRequest& req);

// `hjzones verify`, `calibrate` and `falsify`.
Command add_verify_command(CLI::App& app);
Command add_calibrate_command(CLI::App& app);
Command add_falsify_command(CLI::App& app);

}  // namespace hjzones::cli
