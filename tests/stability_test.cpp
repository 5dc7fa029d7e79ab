// The stable CFL numbers of the schemes (largest_cfl, schemes.hpp), measured on linear advection,
// whose exact solution keeps the initial range forever: a stable solve stays within it (up to a
// non-TVD scheme's small overshoot), an unstable one leaves it by orders of magnitude.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/schemes.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/advection.hpp"

namespace hjzones {
namespace {

enum class Profile { Cone, Step, Sine };

// How far the values leave their initial range [lo, hi] after advecting `profile` on a periodic
// 100-node grid over [-1, 1) for `periods` periods at `cfl` with the Godunov flux and no clamp
// (negative: they stay inside by that much). The solve goes through the dispatch, not solve(),
// so that a pair that validate() refuses can be shown to be unstable; infinity if it overflows.
double overshoot(SpatialScheme scheme, int rk, double cfl, Profile profile, double periods) {
  const Grid<1> grid(std::array<Axis, 1>{Axis{"x", "m", -1, 1, 100, true}});
  systems::Advection<1> sys;
  sys.velocity[0] = 1.0;
  std::vector<double> v(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const double x = grid.coordinate(0, int(f));
    v[f] = profile == Profile::Cone   ? std::abs(x)
           : profile == Profile::Step ? (std::abs(x) < 0.3 ? 1.0 : 0.0)
                                      : std::sin(std::numbers::pi * x);
  }
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double low = *lo, high = *hi;
  SchemeOptions opt;
  opt.scheme = scheme;
  opt.rk_order = rk;
  opt.cfl = cfl;
  opt.dissipation = Dissipation::Godunov;
  opt.threads = 1;
  SolveProblem problem;
  problem.horizon = 2 * periods;
  try {
    detail::dispatch_solve(grid, sys, opt, problem, std::span<double>(v), SolveHooks<double>{},
                           nullptr);
  } catch (const std::runtime_error&) {  // the values became non-finite
    return INFINITY;
  }
  double out = -INFINITY;
  for (double x : v) out = std::max({out, x - high, low - x});
  return out;
}

double worst_overshoot(SpatialScheme scheme, int rk, double cfl, double periods) {
  double worst = -INFINITY;
  for (Profile p : {Profile::Cone, Profile::Step, Profile::Sine})
    worst = std::max(worst, overshoot(scheme, rk, cfl, p, periods));
  return worst;
}

TEST(Stability, EveryStablePairStaysInItsRangeAtItsLargestCfl) {
  for (SpatialScheme s : Schemes::ids)
    for (int rk = 1; rk <= 3; ++rk) {
      const double cfl = largest_cfl(s, rk);
      if (cfl == 0) continue;
      // WENO5 is not TVD: a step overshoots by a few thousandths, and does not grow.
      EXPECT_LT(worst_overshoot(s, rk, cfl, 40), 0.03) << to_string(s) << " RK" << rk;
    }
}

TEST(Stability, TheLimitsAreWhereTheSolvesBlowUp) {
  // ENO2 + RK2 just above its onset (0.98), and the forward-Euler pairs at moderate steps.
  EXPECT_GT(worst_overshoot(SpatialScheme::ENO2, 2, 0.98, 40), 1e6);
  EXPECT_LT(worst_overshoot(SpatialScheme::ENO2, 2, 0.95, 40), 0);
  EXPECT_GT(worst_overshoot(SpatialScheme::ENO2, 1, 0.9, 10), 1e6);
  EXPECT_GT(worst_overshoot(SpatialScheme::WENO5, 1, 0.5, 10), 1);
  // Upwind1 + RK1 is exact at CFL 1 (each step shifts the values by one node).
  EXPECT_NEAR(worst_overshoot(SpatialScheme::Upwind1, 1, 1.0, 10), 0, 1e-9);
}

TEST(Stability, ValidateRefusesTheUnstablePairsNamingTheField) {
  SchemeOptions o;
  o.scheme = SpatialScheme::ENO2;
  o.rk_order = 2;
  o.cfl = 0.9;
  EXPECT_NO_THROW(o.validate());
  o.cfl = 0.95;
  try {
    o.validate();
    ADD_FAILURE() << "cfl 0.95 with ENO2 + RK2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cfl = 0.95 with scheme = eno2 and rk_order = 2 must be "
                                         "at most 0.9"),
              std::string::npos)
        << e.what();
  }
  o.cfl = 0.5;
  o.rk_order = 1;
  for (SpatialScheme s : {SpatialScheme::ENO2, SpatialScheme::WENO5}) {
    o.scheme = s;
    EXPECT_THROW(o.validate(), std::invalid_argument) << to_string(s);
  }
  o.scheme = SpatialScheme::Upwind1;
  o.cfl = 1.0;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace hjzones
