// A library job run from Python (compute, verify, falsify, calibrate): the GIL released while it
// runs, every callback into Python made with the GIL, and one stop flag set by Ctrl-C (SIGINT,
// Python's own handler put back afterwards) or by a callback's exception, which is raised once
// the job has returned; the job's warnings become RuntimeWarning.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <csignal>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hjzones {

class PythonJob {
 public:
  PythonJob() {
    flag_ = false;
    struct sigaction sa {};
    sa.sa_handler = [](int) { flag_ = true; };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &python_handler_);
  }
  ~PythonJob() { sigaction(SIGINT, &python_handler_, nullptr); }
  PythonJob(const PythonJob&) = delete;
  PythonJob& operator=(const PythonJob&) = delete;

  const std::atomic<bool>* stop_flag() const { return &flag_; }
  // Calls f with the GIL; a Python exception it raises stops the job.
  template <class F>
  void call(F&& f) {
    pybind11::gil_scoped_acquire acquire;
    if (failure_) return;
    try {
      f();
    } catch (pybind11::error_already_set& e) {
      failure_ = std::move(e);
      flag_ = true;
    }
  }
  void warning(const std::string& line) { warnings_.push_back(line); }

  // Runs job() without the GIL, then raises as the class comment says; `what` prefixes the
  // warnings ("hjzones.compute").
  template <class Job>
  auto run(const char* what, Job&& job) {
    std::optional<decltype(job())> result;
    {
      pybind11::gil_scoped_release release;
      result.emplace(job());
    }
    for (const std::string& w : warnings_)
      if (PyErr_WarnEx(PyExc_RuntimeWarning, (std::string(what) + ": " + w).c_str(), 1) != 0)
        throw pybind11::error_already_set();
    if (failure_) throw std::move(*failure_);
    if (flag_) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw pybind11::error_already_set();
    }
    return std::move(*result);
  }

 private:
  static inline std::atomic<bool> flag_{false};
  struct sigaction python_handler_ {};
  std::optional<pybind11::error_already_set> failure_;
  std::vector<std::string> warnings_;
};

}  // namespace hjzones
