#include "hjzones/solve_summary.hpp"

#include <fmt/format.h>

namespace hjzones {

std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::ReachedHorizon:
      return "reached horizon";
    case StopReason::Interrupted:
      return "interrupted";
    case StopReason::MaxSteps:
      return "max_steps reached";
  }
  return "?";
}

std::string SolveSummary::report() const {
  return fmt::format(
      "{} after {} steps ({} stages, dt {:.4g}) at s = {:.4g}; {:.3f} s wall; last max change "
      "{:.3g}",
      to_string(reason), steps, stages, dt, final_time, wall_seconds, last_max_change);
}

}  // namespace hjzones
