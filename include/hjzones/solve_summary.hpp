// What a solve reports: per step (StepInfo, for progress displays) and at its end
// (SolveSummary, with why it stopped).
#pragma once

#include <string>
#include <string_view>

namespace hjzones {

struct StepInfo {
  int steps;
  double time;  // time-to-go reached
  double horizon;
  double dt;
};

enum class StopReason { ReachedHorizon, Interrupted, MaxSteps };
std::string_view to_string(StopReason r);

// Returned by every solve.
struct SolveSummary {
  int steps = 0;
  double final_time = 0.0;  // time-to-go s reached
  double wall_seconds = 0.0;
  double last_max_change = 0.0;  // max_x |V_new - V_old| over the last step
  double dt = 0.0;               // the CFL step (the last step of an interval may be shorter)
  StopReason reason = StopReason::ReachedHorizon;
  int stages = 0;  // Runge-Kutta stages evaluated (each one pass over the grid)

  // One line: the stop reason, steps, stages, dt, final time, wall time and last max change,
  // e.g. "reached horizon after 438 steps (1314 stages, dt 0.006401) at s = 2.8; 1.053 s wall;
  // last max change 0.00954".
  std::string report() const;
};

}  // namespace hjzones
