// The module's verification functions: hjzones.verify, falsify, tightness and calibrate run the
// command
// line's jobs (verification_jobs.hpp: the same checks before the first trial, resume, files),
// with progress(done, total) and log(line) callbacks; Ctrl-C stops them (KeyboardInterrupt,
// python_job.hpp), and a calibration keeps its finished rounds for resume=True.
#include "verification_bindings.hpp"

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>

#include <fmt/format.h>

#include "hjzones/verification_jobs.hpp"
#include "python_job.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hjzones {
namespace {

using Progress = std::function<void(std::int64_t, std::int64_t)>;
using Log = std::function<void(const std::string&)>;

// The verification job's events over the Python callbacks.
VerificationJobEvents events(PythonJob& py_job, const Progress& progress, const Log& log) {
  VerificationJobEvents e;
  e.stop_requested = py_job.stop_flag();
  e.progress = [&py_job, progress](std::int64_t done, std::int64_t total) {
    if (progress) py_job.call([&] { progress(done, total); });
  };
  e.message = [&py_job, log](const std::string& line) {
    if (log) py_job.call([&] { log(line); });
  };
  e.warning = [&py_job](const std::string& line) { py_job.warning(line); };
  return e;
}

py::dict verify(const std::string& zone, int trials, std::uint64_t seed, const std::string& dataset,
                const std::string& csv, bool resume, int threads, const Progress& progress,
                const Log& log) {
  VerifyJob job;
  job.zone = zone, job.csv = csv, job.resume = resume;
  job.options.trials = trials, job.options.seed = seed, job.options.threads = threads;
  job.options.dataset = parse_zone_dataset(dataset);
  PythonJob py_job;
  const VerifyJobResult r = py_job.run(
      "hjzones.verify", [&] { return run_verify_job(job, events(py_job, progress, log)); });
  const VerifySummary& s = r.result.summary;
  return py::dict("trials"_a = s.trials,
                  "true_positives"_a = s.counts[int(TrialClass::TruePositive)],
                  "true_negatives"_a = s.counts[int(TrialClass::TrueNegative)],
                  "false_positives"_a = s.counts[int(TrialClass::FalsePositive)],
                  "false_negatives"_a = s.counts[int(TrialClass::FalseNegative)],
                  "false_negative_max"_a = s.false_negative_max,
                  "verified_nothing"_a = s.verified_nothing(), "report"_a = s.report());
}

py::dict falsify(const std::string& zone, int states, std::uint64_t seed,
                 const std::string& dataset, const std::string& counterexamples,
                 const std::string& csv, int threads, const Progress& progress, const Log& log) {
  FalsifyJob job;
  job.zone = zone, job.counterexamples = counterexamples, job.csv = csv;
  job.options.states = states, job.options.seed = seed, job.options.threads = threads;
  job.options.dataset = parse_zone_dataset(dataset);
  PythonJob py_job;
  const FalsifyJobResult r = py_job.run(
      "hjzones.falsify", [&] { return run_falsify_job(job, events(py_job, progress, log)); });
  const FalsifySummary& s = r.result.summary;
  return py::dict("states"_a = s.states, "counterexamples"_a = s.counterexamples,
                  "leaving_counterexamples"_a = s.leaving_counterexamples,
                  "max_value"_a = s.max_value, "max_inside_value"_a = s.max_inside_value,
                  "report"_a = s.report());
}

py::dict tightness(const std::string& zone, int states, std::uint64_t seed,
                   const std::string& dataset, const std::string& csv, int threads,
                   const Progress& progress, const Log& log) {
  TightnessJob job;
  job.zone = zone, job.csv = csv;
  job.options.states = states, job.options.seed = seed, job.options.threads = threads;
  job.options.dataset = parse_zone_dataset(dataset);
  PythonJob py_job;
  const TightnessResult r = py_job.run(
      "hjzones.tightness", [&] { return run_tightness_job(job, events(py_job, progress, log)); });
  const TightnessSummary& s = r.summary;
  return py::dict("states"_a = s.states, "witnessed"_a = s.witnessed, "leaving"_a = s.leaving,
                  "witnessed_lower_bound"_a = s.witnessed_lower_bound(),
                  "zone_fraction"_a = s.zone_fraction, "raw_fraction"_a = s.raw_fraction,
                  "margin_states"_a = s.margin_states, "margin_witnessed"_a = s.margin_witnessed,
                  "report"_a = s.report());
}

py::dict calibrate(const std::string& zone, const std::string& out, int trials, int states,
                   std::uint64_t fit_seed, std::uint64_t confirm_seed, int confirm_states,
                   const std::string& dataset, double per_clearance, bool resume, int threads,
                   const Progress& progress, const Log& log) {
  CalibrationJob job;
  job.zone = zone, job.out = out, job.resume = resume;
  CalibrationOptions& o = job.options;
  o.verify.trials = trials, o.falsify.states = states;
  o.fit_seed = fit_seed, o.confirm_seed = confirm_seed, o.confirm_states = confirm_states;
  o.per_clearance = per_clearance;
  o.verify.threads = o.falsify.threads = threads;
  o.dataset = parse_zone_dataset(dataset);
  PythonJob py_job;
  const CalibrationJobResult r = py_job.run(
      "hjzones.calibrate", [&] { return run_calibration_job(job, events(py_job, progress, log)); });
  const CalibrationSummary& s = r.summary;
  if (!s.found)
    throw std::runtime_error(
        fmt::format("hjzones.calibrate: {}: no margin removed the misses ({})", zone, s.limit));
  return py::dict("margin"_a = r.margin.uniform, "margin_per_clearance"_a = r.margin.per_clearance,
                  "found"_a = s.found, "confirmed"_a = s.confirmed(), "rounds"_a = s.rounds.size(),
                  "written"_a = r.written, "report"_a = s.report());
}

}  // namespace

void bind_verification(py::module_& m) {
  m.def("verify", &verify, "zone"_a, "trials"_a = 22944, "seed"_a = 1, "dataset"_a = "zone",
        "csv"_a = "", "resume"_a = false, "threads"_a = 0, "progress"_a = nullptr,
        "log"_a = nullptr,
        "the paper's completeness protocol on a zone file (hjzones verify): Table I's counts as "
        "a dict; csv= keeps every trial, resume=True continues an interrupted run from it");
  m.def("falsify", &falsify, "zone"_a, "states"_a = 2000, "seed"_a = 1, "dataset"_a = "zone",
        "counterexamples"_a = "", "csv"_a = "", "threads"_a = 0, "progress"_a = nullptr,
        "log"_a = nullptr,
        "the two-player counterexample search on a zone file (hjzones falsify), as a dict");
  m.def("tightness", &tightness, "zone"_a, "states"_a = 2000, "seed"_a = 1, "dataset"_a = "zone",
        "csv"_a = "", "threads"_a = 0, "progress"_a = nullptr, "log"_a = nullptr,
        "the two-player search from states inside a zone file (hjzones tightness): how much of it "
        "a collision is shown to be possible from, as a dict");
  m.def("calibrate", &calibrate, "zone"_a, "out"_a, "trials"_a = 22944, "states"_a = 2000,
        "fit_seed"_a = 1, "confirm_seed"_a = 2, "confirm_states"_a = 5000, "dataset"_a = "zone",
        "per_clearance"_a = 0.0, "resume"_a = false, "threads"_a = 0, "progress"_a = nullptr,
        "log"_a = nullptr,
        "the smallest value margin with no miss, confirmed on a disjoint set (hjzones "
        "calibrate); writes `out` and returns the margin and verdict as a dict");
}

}  // namespace hjzones
