// Verifying, falsifying, measuring the tightness of and calibrating a zone file: the workflows
// behind `hjzones verify`, `falsify`, `tightness` and `calibrate` and Python's hjzones.verify,
// falsify, tightness and calibrate. Each checks its
// options and outputs before the first trial (no output is the zone file, none is named twice,
// none lies in the caller's pictures folder), reports progress, stops on request, writes its
// files atomically, and verify and calibrate resume from what an interrupted run wrote.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "hjzones/calibration.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/tightness.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones {

// The caller's side of a verification job; every member may be empty.
struct VerificationJobEvents {
  // A line for the user, in order (`hjzones verify` prints them on standard output): resuming,
  // the instrument's report, the files written; for calibrate each round and the verdict.
  std::function<void(const std::string&)> message;
  // A line of warning: a leftover temporary removed.
  std::function<void(const std::string&)> warning;
  // (done, total) trials or searched states, now and then.
  std::function<void(std::int64_t, std::int64_t)> progress;
  // Set by the caller to stop soon (Ctrl-C): the finished trials, states or rounds are kept.
  const std::atomic<bool>* stop_requested = nullptr;
};

// How a job's errors name its output paths: "" + "csv" for Python, "--" + "csv" on the command
// line.
struct OutputNames {
  std::string prefix;
  std::string operator()(const char* name) const { return prefix + name; }
};

struct VerifyJob {
  std::string zone;       // the zone file
  VerifyOptions options;  // its dataset included
  std::string csv;        // every trial to this CSV file; "": none
  bool resume = false;    // keep the trials of `csv` from an interrupted run, simulate the rest
  // A folder the caller fills with pictures (`plot`): no output may lie in it; created.
  std::string pictures;
  // The ranks of a distributed job (slab.hpp), each calling with the same job: the items are
  // split among them, and rank 0 reports and writes the files. nullptr: one process.
  SlabComm* comm = nullptr;
  OutputNames names;
  void validate() const;  // throws std::invalid_argument naming the field
};
struct VerifyJobResult {
  Zone zone;            // the zone file, read
  VerifyResult result;  // result.summary.interrupted: stopped; the finished trials in `csv`
};
VerifyJobResult run_verify_job(const VerifyJob& job, const VerificationJobEvents& events = {});

struct FalsifyJob {
  std::string zone;
  FalsifyOptions options;
  std::string csv;              // every searched state; "": none
  std::string counterexamples;  // the counterexamples and their inputs; "": none
  std::string paths;            // the counterexamples' world paths; "": none
  std::string pictures;         // as VerifyJob::pictures
  // The ranks of a distributed job (slab.hpp), each calling with the same job: the items are
  // split among them, and rank 0 reports and writes the files. nullptr: one process.
  SlabComm* comm = nullptr;
  OutputNames names;
  void validate() const;
};
struct FalsifyJobResult {
  Zone zone;  // the zone file, read
  FalsifyResult result;
};
FalsifyJobResult run_falsify_job(const FalsifyJob& job, const VerificationJobEvents& events = {});

struct TightnessJob {
  std::string zone;
  TightnessOptions options;
  std::string csv;  // every drawn state; "": none
  // The ranks of a distributed job (slab.hpp), each calling with the same job: the items are
  // split among them, and rank 0 reports and writes the files. nullptr: one process.
  SlabComm* comm = nullptr;
  OutputNames names;
  void validate() const;
};
TightnessResult run_tightness_job(const TightnessJob& job,
                                  const VerificationJobEvents& events = {});

struct CalibrationJob {
  std::string zone;  // the zone file
  std::string out;   // the calibrated zone file; the finished rounds go to OUT.rounds.csv
  CalibrationOptions options;
  bool resume = false;  // keep the finished rounds of OUT.rounds.csv
  // The ranks of a distributed job (slab.hpp), each calling with the same job: the items are
  // split among them, and rank 0 reports and writes the files. nullptr: one process.
  SlabComm* comm = nullptr;
  OutputNames names;
  void validate() const;
};
struct CalibrationJobResult {
  CalibrationSummary summary;  // interrupted: the finished rounds are in rounds_path
  std::string rounds_path;     // OUT.rounds.csv (removed once `out` is written)
  bool written = false;        // `out` holds the calibrated zone (a margin was found)
  ValueMargin margin;          // the calibrated dataset's whole margin in `out`
};
// Writes `out` whenever a margin was found, confirmed or not (the summary says which).
CalibrationJobResult run_calibration_job(const CalibrationJob& job,
                                         const VerificationJobEvents& events = {});

}  // namespace hjzones
