// A one-line progress bar on stderr for long solves: time reached, steps, elapsed, ETA.
// Draws only when enabled and stderr is a terminal; redraws at most 10 times a second.
#pragma once

#include <atomic>
#include <chrono>
#include <string>

#include "hjzones/solve_summary.hpp"

namespace hjzones {

class ProgressBar {
 public:
  // `enabled` false (e.g. --quiet) silences it; it is also silent when stderr is not a tty.
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  void update(const StepInfo& info);
  void finish();
  bool active() const { return active_; }

 private:
  std::string label_;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

// Installs a handler of SIGINT (Ctrl-C) and SIGTERM (a batch scheduler's kill) that sets the
// returned flag: the first signal stops the solve cleanly at the end of the current step, which
// leaves a checkpoint; a second one restores the default action and terminates.
const std::atomic<bool>* install_interrupt_handler();
// The signal that set the flag (SIGINT or SIGTERM), 0 if none did.
int interrupt_signal();

// Each line of a library report indented by two spaces, under a command's or a job's heading.
std::string indented(const std::string& report);

}  // namespace hjzones
