// Measured convergence orders on linear advection of a smooth profile, whose exact solution
// is V(x, s) = l(x + c s).
#include <cmath>
#include <numbers>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hjzones/solve.hpp"
#include "hjzones/systems/advection.hpp"

namespace hjzones {
namespace {

constexpr double pi = std::numbers::pi;

struct Errors {
  double l1 = 0, linf = 0;
};

// Advects l on an n^N grid over [-1, 1]^N up to s = 0.5 and measures the error at the points
// whose domain of dependence stays inside the grid (all of them when periodic).
template <int N>
Errors advect(int n, bool periodic, SpatialScheme scheme, int rk, double (*l)(double)) {
  std::array<Axis, N> axes;
  for (int k = 0; k < N; ++k) axes[k] = {fmt::format("x{}", k), "m", -1, 1, n, periodic};
  const Grid<N> grid(axes);
  systems::Advection<N> sys;
  for (int k = 0; k < N; ++k) sys.velocity[k] = k == 0 ? 1.0 : 0.5;
  auto exact = [&](std::int64_t f, double s) {
    const auto idx = grid.multi_index(f);
    double v = 0;
    for (int k = 0; k < N; ++k) v += l(grid.coordinate(k, idx[k]) + sys.velocity[k] * s);
    return v;
  };
  std::vector<double> v(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) v[f] = exact(f, 0);
  SchemeOptions opt;
  opt.scheme = scheme;
  opt.rk_order = rk;
  opt.cfl = 0.5;
  SolveProblem problem;
  problem.horizon = 0.5;
  solve(grid, sys, opt, problem, std::span<double>(v));
  Errors e;
  std::int64_t counted = 0;
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto idx = grid.multi_index(f);
    bool inside = true;
    for (int k = 0; k < N && !periodic; ++k) {
      const double x = grid.coordinate(k, idx[k]);
      inside = inside && x > -0.8 && x + sys.velocity[k] * 0.5 < 0.8;
    }
    if (!inside) continue;
    const double d = std::abs(v[f] - exact(f, 0.5));
    e.l1 += d;
    e.linf = std::max(e.linf, d);
    ++counted;
  }
  e.l1 /= double(counted);
  return e;
}

double smooth_periodic(double x) {
  return std::sin(pi * x);
}
double smooth_positive(double x) {
  return 2 + std::sin(pi * x);
}

struct Orders {
  double l1, linf;
};
template <int N>
Orders orders(int n, bool periodic, SpatialScheme s, int rk) {
  auto l = periodic ? smooth_periodic : smooth_positive;
  // On a periodic axis the spacing is 2/n, on a closed one 2/(n-1): refine by doubling cells.
  const Errors a = advect<N>(n, periodic, s, rk, l);
  const Errors b = advect<N>(periodic ? 2 * n : 2 * n - 1, periodic, s, rk, l);
  return {std::log2(a.l1 / b.l1), std::log2(a.linf / b.linf)};
}

TEST(Convergence, FirstOrderUpwindPeriodic) {
  const Orders o = orders<1>(80, true, SpatialScheme::Upwind1, 1);
  EXPECT_NEAR(o.l1, 1.0, 0.15);
  EXPECT_NEAR(o.linf, 1.0, 0.15);
}

TEST(Convergence, Eno2ApproachesSecondOrderPeriodic) {
  const Orders o = orders<1>(80, true, SpatialScheme::ENO2, 2);
  EXPECT_GT(o.l1, 1.8);
  EXPECT_LT(o.l1, 2.3);
}

TEST(Convergence, Weno5ClearlyHigherPeriodic) {
  const Orders o = orders<1>(40, true, SpatialScheme::WENO5, 3);
  EXPECT_GT(o.l1, 2.8);
  EXPECT_GT(o.linf, 2.8);
}

TEST(Convergence, NonPeriodicAwayFromInflowBoundary) {
  EXPECT_NEAR(orders<1>(81, false, SpatialScheme::Upwind1, 1).l1, 1.0, 0.15);
  EXPECT_GT(orders<1>(81, false, SpatialScheme::ENO2, 2).l1, 1.8);
  EXPECT_GT(orders<1>(41, false, SpatialScheme::WENO5, 3).l1, 2.8);
}

TEST(Convergence, TwoDimensionalExercisesSlowAxis) {
  // The first axis is the slow (strided) one: its derivatives come from neighbour lines.
  EXPECT_GT(orders<2>(40, true, SpatialScheme::ENO2, 2).l1, 1.8);
  EXPECT_GT(orders<2>(41, false, SpatialScheme::ENO2, 2).l1, 1.8);
  EXPECT_GT(orders<2>(24, true, SpatialScheme::WENO5, 3).l1, 2.8);
}

}  // namespace
}  // namespace hjzones
