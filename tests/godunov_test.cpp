// The per-axis Godunov flux: its formula against brute force, and a solve with it against a
// reachable set known in closed form.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/godunov.hpp"
#include "hjzones/permuted_system.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/air3d.hpp"
#include "hjzones/systems/rail.hpp"

namespace hjzones {
namespace {

// max (a <= b) or min (a > b) of H(p) = min(lo p, hi p) over the interval between a and b,
// sampled densely (the ends and H's kink at 0 included).
double flux_by_sampling(double lo, double hi, double a, double b) {
  const int n = 20001;
  const double l = std::min(a, b), u = std::max(a, b);
  double best = a <= b ? -1e300 : 1e300;
  for (int i = 0; i <= n; ++i) {
    const double p = i == n ? std::clamp(0.0, l, u) : i == n - 1 ? u : l + (u - l) * i / (n - 1);
    const double h = std::min(lo * p, hi * p);
    best = a <= b ? std::max(best, h) : std::min(best, h);
  }
  return best;
}

// A system that declares its first axis a drift axis, for axis_flux.
struct DriftFirst {
  static constexpr std::array<bool, 2> drift_axes{true, false};
};

// On a declared drift axis (lo == hi) the kernel's upwinding equals the Godunov flux exactly;
// elsewhere axis_flux is the Godunov flux. PermutedSystem carries the declaration into storage
// order.
TEST(GodunovFlux, UpwindingOnDriftAxesIsTheFlux) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-3, 3);
  for (int k = 0; k < 2000; ++k) {
    const double c = k % 9 == 0 ? 0.0 : d(rng), a = d(rng), b = k % 13 == 0 ? a : d(rng);
    const RateRange<double> r{c, c};
    ASSERT_EQ((axis_flux<DriftFirst, 0>(r, a, b)), godunov_flux(r, a, b))
        << c << " " << a << " " << b;
    const RateRange<double> wide{c - 1, c + 1};
    ASSERT_EQ((axis_flux<DriftFirst, 1>(wide, a, b)), godunov_flux(wide, a, b));
  }
  using Permuted = PermutedSystem<systems::RailJoint, systems::RailJoint::storage_order>;
  for (std::size_t k = 0; k < 6; ++k)
    EXPECT_EQ(Permuted::drift_axes[k],
              systems::RailJoint::drift_axes[std::size_t(systems::RailJoint::storage_order[k])]);
}

TEST(GodunovFlux, IsTheExtremumOfTheAxisHamiltonianOverTheInterval) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-3, 3);
  for (int k = 0; k < 2000; ++k) {
    double lo = d(rng), hi = d(rng);
    if (lo > hi) std::swap(lo, hi);
    if (k % 5 == 0) hi = lo;  // a drift axis
    if (k % 7 == 0) lo = 0;   // a saturated speed axis
    const double a = k % 11 == 0 ? 0.0 : d(rng), b = d(rng);
    EXPECT_NEAR(godunov_flux(RateRange<double>{lo, hi}, a, b), flux_by_sampling(lo, hi, a, b), 1e-9)
        << lo << " " << hi << " " << a << " " << b;
  }
}

TEST(GodunovFlux, DriftAxisIsUpwinding) {
  // c > 0 carries information from the + side (V_s = c V_x in time-to-go), c < 0 from the - side.
  EXPECT_EQ(godunov_flux(RateRange<double>{2, 2}, 1.0, 5.0), 10.0);
  EXPECT_EQ(godunov_flux(RateRange<double>{2, 2}, 5.0, 1.0), 2.0);
  EXPECT_EQ(godunov_flux(RateRange<double>{-2, -2}, 1.0, 5.0), -2.0);
  EXPECT_EQ(godunov_flux(RateRange<double>{-2, -2}, 5.0, 1.0), -10.0);
}

TEST(GodunovFlux, RefusedForASystemThatIsNotSeparable) {
  // Air3D's pursuer maximises: not separable, so the flux is refused before any step.
  const Grid<3> grid(std::array<Axis, 3>{Axis{"x", "m", -6, 20, 5, false},
                                         Axis{"y", "m", -10, 10, 5, false},
                                         Axis{"psi", "rad", 0, 6.283185307179586, 5, true}});
  std::vector<double> v(grid.size(), 1.0);
  SchemeOptions opt;
  opt.dissipation = Dissipation::Godunov;
  SolveProblem problem;
  try {
    solve(grid, systems::Air3D{}, opt, problem, std::span<double>(v));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("separable"), std::string::npos) << e.what();
  }
}

// x' = u with |u_i| <= c_i: from the disc |x| <= r the set reachable within s is the disc plus
// the box [-c_0 s, c_0 s] x [-c_1 s, c_1 s], with value V(x, s) = |(|x_i| - c_i s)^+| - r.
struct BoxIntegrator {
  static constexpr int dimension = 2;
  std::array<double, 2> speed{1.0, 0.6};
  template <class T>
  T hamiltonian(const Point<T, 2>&, const std::array<T, 2>& p) const {
    return -T(speed[0]) * std::abs(p[0]) - T(speed[1]) * std::abs(p[1]);
  }
  template <class T>
  std::array<T, 2> partial_bounds(const Point<T, 2>&) const {
    return {T(speed[0]), T(speed[1])};
  }
  template <class T>
  std::array<RateRange<T>, 2> rate_ranges(const Point<T, 2>&) const {
    return {RateRange<T>{-T(speed[0]), T(speed[0])}, RateRange<T>{-T(speed[1]), T(speed[1])}};
  }
};
static_assert(SeparableSystem<BoxIntegrator, float>);

double box_value(const BoxIntegrator& sys, double x, double y, double s, double r) {
  const double dx = std::max(std::abs(x) - sys.speed[0] * s, 0.0);
  const double dy = std::max(std::abs(y) - sys.speed[1] * s, 0.0);
  return std::hypot(dx, dy) - r;
}

struct SetError {
  int left_out = 0;           // nodes of the exact set with V_numeric > 0
  int exact_nodes = 0;        // nodes of the exact set
  double boundary_error = 0;  // max |V_numeric - V_exact| near the boundary, margin removed
};

// The solve from the disc target on an n x n grid; with `sound_sampling` the target is lowered by
// the cell's half-diagonal (G is 1-Lipschitz, so a node is inside if any point of its cell is).
SetError box_reach(int n, Dissipation flux, bool sound_sampling) {
  const BoxIntegrator sys;
  const double r = 0.3, horizon = 1.0;
  const Grid<2> grid(std::array<Axis, 2>{Axis{"x", "m", -2.5, 2.5, n, false},
                                         Axis{"y", "m", -2.5, 2.5, n, false}});
  const double margin = sound_sampling ? std::hypot(grid.spacing(0), grid.spacing(1)) / 2 : 0.0;
  std::vector<float> v(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto i = grid.multi_index(f);
    v[f] = float(box_value(sys, grid.coordinate(0, i[0]), grid.coordinate(1, i[1]), 0, r) - margin);
  }
  SchemeOptions opt;
  opt.dissipation = flux;
  SolveProblem problem;
  problem.horizon = horizon;
  solve(grid, sys, opt, problem, std::span<float>(v));
  SetError e;
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto i = grid.multi_index(f);
    const double exact =
        box_value(sys, grid.coordinate(0, i[0]), grid.coordinate(1, i[1]), horizon, r);
    if (exact <= 0) ++e.exact_nodes, e.left_out += v[f] > 0;
    if (std::abs(exact) < 0.3)
      e.boundary_error = std::max(e.boundary_error, std::abs(v[f] + margin - exact));
  }
  return e;
}

TEST(GodunovFlux, BoxReachSetOverApproximatedOnCoarseGridsAndConvergent) {
  // The disc of radius 0.3 m at spacing 0.5 m holds one node: sampled at the nodes, Lax-
  // Friedrichs loses nearly the whole set, and even the Godunov flux leaves nodes out at 0.25 m.
  const SetError lf = box_reach(11, Dissipation::GlobalLF, false);
  EXPECT_GE(lf.left_out, lf.exact_nodes / 2);
  EXPECT_GT(box_reach(21, Dissipation::Godunov, false).left_out, 0);
  // The Godunov flux with the target sampled soundly keeps every node of the exact set.
  for (int n : {11, 21, 41, 81}) {
    const SetError e = box_reach(n, Dissipation::Godunov, true);
    EXPECT_GT(e.exact_nodes, 0);
    EXPECT_EQ(e.left_out, 0) << n << " nodes per axis";
  }
  // ... and converges near the boundary (about order 0.6: the set's corners are kinks of V).
  double last = box_reach(41, Dissipation::Godunov, true).boundary_error;
  for (int n : {81, 161}) {
    const double err = box_reach(n, Dissipation::Godunov, true).boundary_error;
    EXPECT_LT(err, 0.75 * last) << n << " nodes per axis";
    last = err;
  }
}

}  // namespace
}  // namespace hjzones
