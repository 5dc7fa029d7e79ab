// Settings of one level-set solve, split into how to solve (SchemeOptions: the numerical method
// and its resources) and what to solve (SolveProblem: the interval, the mode, where to stop),
// each with documented defaults and validate().
#pragma once

#include <string_view>
#include <vector>

#include "hjzones/boundary.hpp"

namespace hjzones {

// Spatial derivative schemes, each defined once in include/hjzones/schemes/ and listed in
// include/hjzones/schemes.hpp (docs/numerics.md). `Count` is not a scheme: it counts them, so
// that a scheme added here but missing from the list fails to compile.
enum class SpatialScheme { Upwind1, ENO2, WENO5, Count };
// The numerical Hamiltonian: Lax-Friedrichs with one dissipation coefficient per axis for the
// whole grid (GlobalLF) or per point (LocalLF), or the per-axis Godunov flux of a separable
// system (godunov.hpp), which adds no dissipation.
enum class Dissipation { GlobalLF, LocalLF, Godunov };
// Backward reachable set, or tube (the right-hand side clamped to min(H, 0)).
enum class ReachMode { Set, Tube };
// Accuracy presets: low = Upwind1 + RK1, medium = ENO2 + RK2, high = WENO5 + RK3 at CFL 0.75,
// very_high = WENO5 + RK3 at CFL 0.5 (a smaller step for the same scheme).
enum class Accuracy { Low, Medium, High, VeryHigh };

// More OpenMP threads than this are refused (libgomp fails on 100000 threads).
inline constexpr int max_threads = 1024;
// The OpenMP team for a `threads` argument: `threads`, or OpenMP's default for 0. Every parallel
// entry point (solves, queries, verification) takes its team from here, so the library, the
// command line and Python refuse the same counts: std::invalid_argument naming `what` outside
// [0, max_threads].
int team_size(int threads, std::string_view what);

// How to solve: the same for every solve of a computation (a scenario's [solver] table).
struct SchemeOptions {
  SpatialScheme scheme = SpatialScheme::ENO2;
  int rk_order = 2;  // TVD Runge-Kutta order, 1..3 (Shu & Osher 1988)
  // dt = cfl / max_x sum_i alpha_i(x) / h_i, in (0, largest_cfl(scheme, rk_order)]
  double cfl = 0.75;
  Dissipation dissipation = Dissipation::GlobalLF;
  // Ghost values beyond a non-periodic face (boundary.hpp): extrapolated away from zero (the
  // toolboxes' choice, kept for the solver's examples), or the edge's own value (no inflow: the
  // zones' choice, which keeps every value within its target's range).
  Boundary boundary = Boundary::Extrapolate;
  // Hold each Euler stage's new value within the range of the node and its axis neighbours (the
  // first-order scheme's maximum principle; stage_kernel.hpp). Off for the solver's examples
  // (their convergence orders are measured without it); the zones turn it on: ENO2 undershot
  // the target's minimum on 36 % of the lane change demo's baseline nodes.
  bool bounded = false;
  int threads = 0;  // OpenMP threads, 0..max_threads; 0 = OpenMP's default
  // Refused before anything is allocated when the CFL step needs more steps than this to reach
  // the horizon (a horizon of 1e300 s, a speed of 1e9 m/s or a CFL of 1e-300 would never end).
  // The shipped scenarios need 100 to 300 steps per solve; raise it to run a longer solve.
  double step_limit = 100000;

  void apply(Accuracy preset);
  // Throws std::invalid_argument naming the offending field and its constraint. An unknown
  // scheme is refused where the scheme is dispatched (with_scheme).
  void validate() const;
};

// What to solve: one solve's interval in time-to-go, its mode and where it stops.
struct SolveProblem {
  double horizon = 1.0;  // final time-to-go s, > 0
  ReachMode mode = ReachMode::Set;
  std::vector<double> snapshot_times;  // increasing, in (0, horizon]; solver lands on each
  double start_time = 0.0;    // resume: the values hold V at this time-to-go, in [0, horizon]
  int max_steps = 100000000;  // stops the solve after this many steps (StopReason::MaxSteps)

  // Throws std::invalid_argument naming the offending field and its constraint.
  void validate() const;
};

// The spellings and ghost widths come from the scheme list (include/hjzones/schemes.hpp); an
// unknown scheme value throws std::invalid_argument.
std::string_view to_string(SpatialScheme s);
// Number of ghost values per side a scheme needs on a non-periodic axis.
int ghost_width(SpatialScheme s);
// The largest CFL number at which `s` with TVD Runge-Kutta of order `rk_order` (1..3) is stable
// (schemes.hpp says how it was measured); 0 for a pair unstable at every step. Throws
// std::invalid_argument for an unknown scheme or an order outside 1..3.
double largest_cfl(SpatialScheme s, int rk_order);
// The allowed scheme spellings, "upwind1|eno2|weno5".
std::string_view scheme_names();

std::string_view to_string(Dissipation d);
// The allowed dissipation spellings, "global|local|godunov".
inline constexpr std::string_view dissipation_names = "global|local|godunov";
std::string_view to_string(ReachMode m);
// Parse the command-line spellings (scheme_names(), dissipation_names, set|tube,
// low|medium|high|very_high); throw std::invalid_argument listing the allowed values.
SpatialScheme parse_scheme(std::string_view s);
Dissipation parse_dissipation(std::string_view s);
ReachMode parse_mode(std::string_view s);
Accuracy parse_accuracy(std::string_view s);

}  // namespace hjzones
