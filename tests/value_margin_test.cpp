// The local value margin on a reach tube whose exact set is known: a margin that grows with the
// clearance covers the grid's error everywhere with less volume than the uniform margin that
// does the same, because the error grows with the distance the front has travelled.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/solve.hpp"
#include "hjzones/solver_options.hpp"
#include "hjzones/system.hpp"
#include "hjzones/value_margin.hpp"

namespace hjzones {
namespace {

// A planar integrator with a faster x than y: x' = (a u_1, b u_2), |u| <= 1. From x the states
// reached within s form the filled ellipse x + s E, E with semi-axes (a, b), so the tube of a
// disc of radius r is the disc widened by s E: the front travels a s along x and b s along y.
// H(p) = min_u p . f = -sqrt(a^2 p_1^2 + b^2 p_2^2).
struct EllipticIntegrator {
  static constexpr int dimension = 2;
  double a = 3.0, b = 0.5;

  template <class T>
  T hamiltonian(const Point<T, 2>&, const std::array<T, 2>& p) const {
    return -std::sqrt(T(a * a) * p[0] * p[0] + T(b * b) * p[1] * p[1]);
  }
  template <class T>
  std::array<T, 2> partial_bounds(const Point<T, 2>&) const {
    return {T(a), T(b)};
  }
};

// Distance from (x, y) to the filled ellipse with semi-axes (A, B): 0 inside, else the
// minimum over the boundary points (A cos t, B sin t), taken on a fine sample of t and refined
// by golden-section search around the best sample (where the squared distance is unimodal).
double distance_to_filled_ellipse(double x, double y, double A, double B) {
  if ((x / A) * (x / A) + (y / B) * (y / B) <= 1) return 0;
  const auto d2 = [&](double t) {
    return std::pow(x - A * std::cos(t), 2) + std::pow(y - B * std::sin(t), 2);
  };
  constexpr int samples = 2048;
  const double step = 2 * std::numbers::pi / samples;
  int best = 0;
  for (int i = 1; i < samples; ++i)
    if (d2(i * step) < d2(best * step)) best = i;
  double lo = (best - 1) * step, hi = (best + 1) * step;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 80; ++i) {
    const double t1 = hi - g * (hi - lo), t2 = lo + g * (hi - lo);
    if (d2(t1) < d2(t2))
      hi = t2;
    else
      lo = t1;
  }
  return std::sqrt(d2(0.5 * (lo + hi)));
}

// The smallest margin of the shape a + per_clearance c that puts every node of the exact tube
// in the zone {V <= m}: the oracle's calibration (the instruments' rounds find it by simulation).
ValueMargin smallest_covering_margin(std::span<const float> v, std::span<const double> clearance,
                                     std::span<const char> exact, double per_clearance) {
  double a = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (exact[i]) a = std::max(a, double(v[i]) - per_clearance * clearance[i]);
  return {a, per_clearance};
}

struct CoveringZones {
  std::int64_t exact_nodes = 0, raw_missed = 0;
  ValueMargin uniform, local;  // the smallest covering margins: uniform, and the best local one
  std::int64_t uniform_nodes = 0, local_nodes = 0;
  std::int64_t missed = 0;  // nodes of the exact tube outside a covering zone (of any shape)
};

// The exact tube, the solved one, and the smallest covering zone of each margin shape; the
// local margin's growth is the one of `growths` that gives the smallest zone (as the project
// picks it from the instruments' misses).
CoveringZones covering_zones(Accuracy accuracy, std::span<const double> growths) {
  const EllipticIntegrator sys;  // the front travels 9 m along x and 1.5 m along y
  constexpr double r = 1.1, horizon = 3.0;
  const Grid<2> grid(
      std::array<Axis, 2>{Axis{"x", "m", -12, 12, 97, false}, Axis{"y", "m", -4, 4, 33, false}});
  std::vector<float> v(grid.size());
  std::vector<double> clearance(grid.size());
  std::vector<char> exact(grid.size());
  for (std::int64_t i = 0; i < grid.size(); ++i) {
    const auto idx = grid.multi_index(i);
    const double x = grid.coordinate(0, idx[0]), y = grid.coordinate(1, idx[1]);
    v[i] = float(std::hypot(x, y) - r);
    clearance[i] = std::max(0.0, std::hypot(x, y) - r);
    exact[i] = distance_to_filled_ellipse(x, y, sys.a * horizon, sys.b * horizon) <= r;
  }
  SchemeOptions opt;
  opt.apply(accuracy);
  SolveProblem problem;
  problem.mode = ReachMode::Tube;
  problem.horizon = horizon;
  EXPECT_EQ(solve(grid, sys, opt, problem, std::span<float>(v)).reason, StopReason::ReachedHorizon);

  // The zone {V <= m}: its node count, and the nodes of the exact tube it leaves out.
  const auto zone = [&](const ValueMargin& m) {
    std::pair<std::int64_t, std::int64_t> nodes_missed{0, 0};
    for (std::int64_t i = 0; i < grid.size(); ++i) {
      const bool in = v[i] <= m.at(clearance[i]);
      nodes_missed.first += in;
      nodes_missed.second += exact[i] && !in;
    }
    return nodes_missed;
  };
  CoveringZones z;
  z.exact_nodes = std::count(exact.begin(), exact.end(), char(1));
  z.raw_missed = zone({}).second;
  z.uniform = smallest_covering_margin(v, clearance, exact, 0);
  std::tie(z.uniform_nodes, z.missed) = zone(z.uniform);
  z.local_nodes = z.uniform_nodes + 1;
  for (const double b : growths) {
    const ValueMargin m = smallest_covering_margin(v, clearance, exact, b);
    const auto [nodes, missed] = zone(m);
    z.missed += missed;
    if (nodes < z.local_nodes) z.local = m, z.local_nodes = nodes;
  }
  return z;
}

// On this coarse grid the first-order scheme's error reaches 0.21 m, ENO2's 0.04 m, both growing
// with the distance the front has travelled, as on the zones' grids. Of the exact tube's 1,409
// nodes: upwind1 0.21 m adds 32 nodes, 0.04 m + 0.02 c adds 4; ENO2 0.04 m adds 8, 0.005 c none.
TEST(ValueMargin, LocalMarginContainsTheExactTubeWithLessVolumeThanUniform) {
  const std::array<double, 6> growths{0.002, 0.005, 0.01, 0.02, 0.05, 0.1};
  for (const Accuracy accuracy : {Accuracy::Low, Accuracy::Medium}) {
    SCOPED_TRACE(accuracy == Accuracy::Low ? "upwind1 + RK1" : "ENO2 + RK2");
    const CoveringZones z = covering_zones(accuracy, growths);
    // The grid's error is real: without a margin the zone misses part of the exact tube.
    EXPECT_GT(z.raw_missed, z.exact_nodes / 100);
    EXPECT_EQ(z.missed, 0);
    // The local margin is smaller where the vehicles nearly touch and adds less than half the
    // uniform margin's excess over the exact tube.
    EXPECT_LT(z.local.uniform, z.uniform.uniform / 2)
        << z.local.describe() << " against " << z.uniform.describe();
    EXPECT_LT(z.local_nodes - z.exact_nodes, (z.uniform_nodes - z.exact_nodes) / 2)
        << "exact tube " << z.exact_nodes << " nodes, uniform zone " << z.uniform_nodes
        << ", local " << z.local_nodes << " (" << z.local.describe() << ")";
  }
}

}  // namespace
}  // namespace hjzones
