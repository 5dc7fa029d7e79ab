#pragma once

#include <string>

#include "flags.hpp"
#include "hjzones/verification_jobs.hpp"

namespace hjzones::cli {

// Each command: the library's job (verification_jobs.hpp), the dataset's spelling, pictures in
// the job's `pictures` folder, and no progress with `quiet`.
struct VerifyRequest {
  VerifyJob job;
  std::string dataset = "zone";
  bool quiet = false;
};
int run_verify(const VerifyRequest& req);

struct FalsifyRequest {
  FalsifyJob job;
  std::string dataset = "zone";
  int plot_count = 12;  // pictures of the counterexamples of largest zone value
  bool quiet = false;
};
int run_falsify(const FalsifyRequest& req);

struct TightnessRequest {
  TightnessJob job;
  std::string dataset = "zone";
  bool quiet = false;
};
int run_tightness(const TightnessRequest& req);

struct CalibrateRequest {
  CalibrationJob job;
  bool quiet = false;
};
int run_calibrate(const CalibrateRequest& req);

// `hjzones verify`, `calibrate`, `falsify` and `tightness`; `ranks`: under mpirun, the job's ranks
// (the trials and searched states split among them, rank 0 printing and writing), else nullptr.
Command add_verify_command(CLI::App& app, SlabComm* ranks);
Command add_calibrate_command(CLI::App& app, SlabComm* ranks);
Command add_falsify_command(CLI::App& app, SlabComm* ranks);
Command add_tightness_command(CLI::App& app, SlabComm* ranks);

}  // namespace hjzones::cli
