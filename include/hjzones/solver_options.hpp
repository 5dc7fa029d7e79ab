// Settings of one level-set solve, with documented defaults and validate().
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hjzones {

// Spatial derivative schemes (Osher & Fedkiw 2003, ch. 3). Stencil half-widths 1, 2, 3.
enum class SpatialScheme { Upwind1, ENO2, WENO5 };
// Lax-Friedrichs dissipation: one coefficient per axis for the whole grid, or per point.
enum class Dissipation { GlobalLF, LocalLF };
// Backward reachable set, or tube (the right-hand side clamped to min(H, 0)).
enum class ReachMode { Set, Tube };
// Accuracy presets: low = Upwind1 + RK1, medium = ENO2 + RK2, high = WENO5 + RK3 at CFL 0.75,
// very_high = WENO5 + RK3 at CFL 0.5 (a smaller step for the same scheme).
enum class Accuracy { Low, Medium, High, VeryHigh };

// More OpenMP threads than this are refused (libgomp fails on 100000 threads).
inline constexpr int max_threads = 1024;

struct SolverOptions {
  SpatialScheme scheme = SpatialScheme::ENO2;
  int rk_order = 2;   // TVD Runge-Kutta order, 1..3 (Shu & Osher 1988)
  double cfl = 0.75;  // dt = cfl / max_x sum_i alpha_i(x) / h_i, in (0, 1]
  Dissipation dissipation = Dissipation::GlobalLF;
  ReachMode mode = ReachMode::Set;
  double horizon = 1.0;                // final time-to-go s, > 0
  std::vector<double> snapshot_times;  // increasing, in (0, horizon]; solver lands on each
  int threads = 0;                     // OpenMP threads, 0..max_threads; 0 = OpenMP's default
  // Refused before anything is allocated when the CFL step needs more steps than this to reach
  // the horizon (a horizon of 1e300 s, a speed of 1e9 m/s or a CFL of 1e-300 would never end).
  // The shipped scenarios need 100 to 300 steps per solve; raise it to run a longer solve.
  double step_limit = 100000;
  int max_steps = 100000000;  // stops the solve after this many steps (StopReason::MaxSteps)
  double start_time = 0.0;    // resume: the values hold V at this time-to-go, in [0, horizon]

  void apply(Accuracy preset);
  // Throws std::invalid_argument naming the offending field and its constraint.
  void validate() const;
};

std::string_view to_string(SpatialScheme s);
std::string_view to_string(Dissipation d);
std::string_view to_string(ReachMode m);
// Parse the command-line spellings (upwind1|eno2|weno5, global|local, set|tube,
// low|medium|high|very_high); throw std::invalid_argument listing the allowed values.
SpatialScheme parse_scheme(std::string_view s);
Dissipation parse_dissipation(std::string_view s);
ReachMode parse_mode(std::string_view s);
Accuracy parse_accuracy(std::string_view s);

// Number of ghost values per side a scheme needs on a non-periodic axis.
constexpr int ghost_width(SpatialScheme s) {
  return s == SpatialScheme::Upwind1 ? 1 : s == SpatialScheme::ENO2 ? 2 : 3;
}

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
};

}  // namespace hjzones
