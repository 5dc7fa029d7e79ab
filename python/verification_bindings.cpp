// The module's verification functions: hjzones.verify, falsify and calibrate run the command
// line's jobs (verification_jobs.hpp: the same checks before the first trial, resume, files),
// with progress(done, total) and log(line) callbacks; Ctrl-C stops them (KeyboardInterrupt), and
// a calibration keeps its finished rounds for resume=True.
#include "verification_bindings.hpp"

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hjzones/verification_jobs.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hjzones {
namespace {

using Progress = std::function<void(std::int64_t, std::int64_t)>;
using Log = std::function<void(const std::string&)>;

// One job's stop flag: set by SIGINT while the job runs (Python's own handler is put back
// afterwards) and by an exception of a callback, which is raised once the job has returned.
class JobStop {
 public:
  JobStop() {
    flag_ = false;
    struct sigaction sa {};
    sa.sa_handler = [](int) { flag_ = true; };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &python_handler_);
  }
  ~JobStop() { sigaction(SIGINT, &python_handler_, nullptr); }
  JobStop(const JobStop&) = delete;
  JobStop& operator=(const JobStop&) = delete;

  // The job's events over the Python callbacks, each called with the GIL.
  VerificationJobEvents events(const Progress& progress, const Log& log) {
    VerificationJobEvents e;
    e.stop_requested = &flag_;
    e.progress = [this, progress](std::int64_t done, std::int64_t total) {
      if (progress) call([&] { progress(done, total); });
    };
    e.message = [this, log](const std::string& line) {
      if (log) call([&] { log(line); });
    };
    e.warning = [this](const std::string& line) { warnings_.push_back(line); };
    return e;
  }
  // After the job, with the GIL: its warnings as RuntimeWarning, then a callback's exception or
  // KeyboardInterrupt for a Ctrl-C.
  void raise(const char* what) {
    for (const std::string& w : warnings_)
      if (PyErr_WarnEx(PyExc_RuntimeWarning, (std::string(what) + ": " + w).c_str(), 1) != 0)
        throw py::error_already_set();
    if (failure_) throw std::move(*failure_);
    if (flag_) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
  }

 private:
  template <class F>
  void call(F&& f) {
    py::gil_scoped_acquire acquire;
    if (failure_) return;
    try {
      f();
    } catch (py::error_already_set& e) {
      failure_ = std::move(e);
      flag_ = true;
    }
  }
  static inline std::atomic<bool> flag_{false};
  struct sigaction python_handler_ {};
  std::optional<py::error_already_set> failure_;
  std::vector<std::string> warnings_;
};

py::dict verify(const std::string& zone, int trials, std::uint64_t seed, const std::string& dataset,
                const std::string& csv, bool resume, int threads, const Progress& progress,
                const Log& log) {
  VerifyJob job;
  job.zone = zone, job.csv = csv, job.resume = resume;
  job.options.trials = trials, job.options.seed = seed, job.options.threads = threads;
  job.options.dataset = parse_zone_dataset(dataset);
  JobStop stop;
  VerifyJobResult r;
  {
    py::gil_scoped_release release;
    r = run_verify_job(job, stop.events(progress, log));
  }
  stop.raise("hjzones.verify");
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
  JobStop stop;
  FalsifyJobResult r;
  {
    py::gil_scoped_release release;
    r = run_falsify_job(job, stop.events(progress, log));
  }
  stop.raise("hjzones.falsify");
  const FalsifySummary& s = r.result.summary;
  return py::dict("states"_a = s.states, "counterexamples"_a = s.counterexamples,
                  "leaving_counterexamples"_a = s.leaving_counterexamples,
                  "max_value"_a = s.max_value, "max_inside_value"_a = s.max_inside_value,
                  "report"_a = s.report());
}

py::dict calibrate(const std::string& zone, const std::string& out, int trials, int states,
                   std::uint64_t fit_seed, std::uint64_t confirm_seed, const std::string& dataset,
                   bool resume, int threads, const Progress& progress, const Log& log) {
  CalibrationJob job;
  job.zone = zone, job.out = out, job.resume = resume;
  CalibrationOptions& o = job.options;
  o.verify.trials = trials, o.falsify.states = states;
  o.fit_seed = fit_seed, o.confirm_seed = confirm_seed;
  o.verify.threads = o.falsify.threads = threads;
  o.dataset = parse_zone_dataset(dataset);
  JobStop stop;
  CalibrationJobResult r;
  {
    py::gil_scoped_release release;
    r = run_calibration_job(job, stop.events(progress, log));
  }
  stop.raise("hjzones.calibrate");
  const CalibrationSummary& s = r.summary;
  if (!s.found)
    throw std::runtime_error(
        fmt::format("hjzones.calibrate: {}: no margin removed the misses ({})", zone, s.limit));
  return py::dict("margin"_a = r.margin, "found"_a = s.found, "confirmed"_a = s.confirmed(),
                  "rounds"_a = s.rounds.size(), "written"_a = r.written, "report"_a = s.report());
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
  m.def("calibrate", &calibrate, "zone"_a, "out"_a, "trials"_a = 22944, "states"_a = 2000,
        "fit_seed"_a = 1, "confirm_seed"_a = 2, "dataset"_a = "zone", "resume"_a = false,
        "threads"_a = 0, "progress"_a = nullptr, "log"_a = nullptr,
        "the smallest value margin with no miss, confirmed on a disjoint set (hjzones "
        "calibrate); writes `out` and returns the margin and verdict as a dict");
}

}  // namespace hjzones
